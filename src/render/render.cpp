// The CPU instantiation of the tracer and the frame loop, and the backend choice.
#include "base/error.h"
#include "render/frame_loop_impl.h"

namespace sheer {

template class Tracer<CpuBackend>;
template class FrameLoop<CpuBackend>;

std::unique_ptr<Renderer> MakeRenderer(BackendKind backend, const Scene& scene) {
  if (backend == BackendKind::kCuda) {
#if SHEER_HAS_CUDA
    return MakeCudaRenderer(scene);
#else
    throw Error("this build has no CUDA backend");
#endif
  }
  return std::make_unique<RendererOn<CpuBackend>>(scene);
}

}  // namespace sheer
