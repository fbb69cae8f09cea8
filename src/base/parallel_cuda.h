// The CUDA side of the parallel seam; included only by the thin .cu units.
#pragma once

#include <thrust/device_vector.h>
#include <thrust/system/cuda/execution_policy.h>

#include "base/parallel.h"

namespace sheer {

struct CudaBackend {
  static constexpr BackendKind kKind = BackendKind::kCuda;
  template <class T>
  using Vector = thrust::device_vector<T>;
  static auto Policy() { return thrust::cuda::par; }
  template <class T>
  static T Read(const T* p) {
    return *thrust::device_pointer_cast(p);
  }
};

}  // namespace sheer
