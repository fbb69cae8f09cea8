// The CUDA frame source.
#include "base/parallel_cuda.h"
#include "viewer/frame_source_impl.h"

namespace sheer {

template class FrameSourceOn<CudaBackend>;

std::unique_ptr<FrameSource> MakeCudaFrameSource(const Scene& scene) {
  return std::make_unique<FrameSourceOn<CudaBackend>>(scene);
}

}  // namespace sheer
