// The cloth simulation on the CPU backend.
#include "cloth/cloth_impl.h"

namespace sheer {

template class ClothSimulation<CpuBackend>;

}  // namespace sheer
