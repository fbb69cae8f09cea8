// The CPU instantiation of the Zhou et al. 2008 builder.
#include "kdtree/zhou_impl.h"

namespace sheer {

template class ZhouBuilder<CpuBackend>;

#if !SHEER_HAS_CUDA
void BuildZhouOnCuda(const Triangles&, int, bool, KdTree<CpuBackend>*, std::vector<double>*) {
  throw Error("this build has no CUDA backend");
}
#endif

}  // namespace sheer
