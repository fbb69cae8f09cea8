// The CPU instantiation of the Zhou et al. 2008 builder.
#include "kdtree/zhou_impl.h"

namespace sheer {

template class ZhouBuilder<CpuBackend>;

}  // namespace sheer
