// The cloth simulation on the CUDA backend: the same kernels as cloth.cpp.
#include "base/parallel_cuda.h"
#include "cloth/cloth_impl.h"

namespace sheer {

template class ClothSimulation<CudaBackend>;

}  // namespace sheer
