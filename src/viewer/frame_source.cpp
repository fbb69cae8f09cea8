// The CPU frame source and the backend choice.
#include "base/error.h"
#include "viewer/frame_source_impl.h"

namespace sheer {

template class FrameSourceOn<CpuBackend>;

std::unique_ptr<FrameSource> MakeFrameSource(BackendKind backend, const Scene& scene) {
  if (backend == BackendKind::kCuda) {
#if SHEER_HAS_CUDA
    return MakeCudaFrameSource(scene);
#else
    throw Error("this build has no CUDA backend");
#endif
  }
  return std::make_unique<FrameSourceOn<CpuBackend>>(scene);
}

}  // namespace sheer
