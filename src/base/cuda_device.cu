// CUDA device discovery for the run-time backend choice.
#include <cuda_runtime.h>

#include "base/parallel.h"

namespace sheer {

bool CudaBackendBuilt() { return true; }

int CudaDeviceCount() {
  int count = 0;
  if (cudaGetDeviceCount(&count) != cudaSuccess) {
    cudaGetLastError();
    return 0;
  }
  return count;
}

}  // namespace sheer
