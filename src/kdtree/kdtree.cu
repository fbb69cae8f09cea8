// The CUDA instantiation of the Zhou et al. 2008 builder.
#include "base/parallel_cuda.h"
#include "kdtree/zhou_impl.h"

namespace sheer {

template class ZhouBuilder<CudaBackend>;

}  // namespace sheer
