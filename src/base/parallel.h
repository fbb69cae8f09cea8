// The one parallel seam. Every data-parallel step is a Thrust algorithm or a ParallelFor on a
// backend's execution policy. Kernels are templates over the backend: CPU units instantiate
// them with CpuBackend (Thrust's OpenMP system, all cores), the thin .cu units with CudaBackend.
#pragma once

#include <thrust/for_each.h>
#include <thrust/host_vector.h>
#include <thrust/iterator/counting_iterator.h>
#include <thrust/system/omp/execution_policy.h>
#include <cstdint>

#include "base/common.h"

namespace sheer {

enum class BackendKind { kCpu, kCuda };

struct CpuBackend {
  static constexpr BackendKind kKind = BackendKind::kCpu;
  template <class T>
  using Vector = thrust::host_vector<T>;
  static auto Policy() { return thrust::omp::par; }
  // Reads one value that lives in this backend's memory.
  template <class T>
  static T Read(const T* p) {
    return *p;
  }
};

// Raw pointer to a backend vector's storage, for use inside kernels.
template <class V>
auto Data(V& v) {
  return thrust::raw_pointer_cast(v.data());
}
template <class V>
auto Data(const V& v) {
  return thrust::raw_pointer_cast(v.data());
}

// Runs f(i) for i in [0, n) on backend B. `description` names the stage for profiles. On the CPU,
// fewer than `team_from` items run on the calling thread: for a cheap step over few items,
// waking the team costs more than the work.
template <class B, class F>
void ParallelFor(const char* description, int64_t n, F f, int64_t team_from = 2) {
  (void)description;
  (void)team_from;
  if (n <= 0) return;
  if constexpr (B::kKind == BackendKind::kCpu) {
    // Work items differ in cost (a ray through glass, a small root of a dense cloth), so chunks
    // go to whichever thread is free, large ones first.
#pragma omp parallel for schedule(guided) if (n >= team_from)
    for (int64_t i = 0; i < n; ++i) f(i);
  } else {
    thrust::for_each_n(B::Policy(), thrust::counting_iterator<int64_t>(0), n, f);
  }
}

// ParallelFor for items of equal cost in a loop run hundreds of times a frame (the cloth's
// substeps), or in passes that read what the pass before wrote (the kd-tree's large stage): on
// the CPU one even share of [0, n) per thread, the same share every call, since handing out
// guided chunks costs more there than any imbalance, and sends the data to the other core.
template <class B, class F>
void ParallelForEven(const char* description, int64_t n, F f) {
  if constexpr (B::kKind == BackendKind::kCpu) {
    if (n <= 0) return;
#pragma omp parallel for schedule(static)
    for (int64_t i = 0; i < n; ++i) f(i);
  } else {
    ParallelFor<B>(description, n, f);
  }
}

// Sets the number of CPU worker threads (0: all cores). Returns the count now in use.
int SetThreadCount(int threads);
int ThreadCount();

// True where this binary was built with the CUDA backend.
bool CudaBackendBuilt();
// Number of CUDA devices present (0 when none or when the backend is not built).
int CudaDeviceCount();

// Chooses the backend the user asked for ("cpu" or "cuda"). Asking for CUDA where it is not
// built or no GPU is present prints one line and falls back to the CPU.
BackendKind ChooseBackend(const char* requested);
const char* BackendName(BackendKind kind);

}  // namespace sheer
