// The CUDA instantiation of the tracer and the frame loop.
#include "base/parallel_cuda.h"
#include "render/frame_loop_impl.h"

namespace sheer {

template class Tracer<CudaBackend>;
template class FrameLoop<CudaBackend>;

std::unique_ptr<Renderer> MakeCudaRenderer(const Scene& scene) {
  return std::make_unique<RendererOn<CudaBackend>>(scene);
}

}  // namespace sheer
