// The one parallel seam. Every data-parallel step is a ParallelFor (or a Thrust algorithm on a
// backend's execution policy). Kernels are templates over the backend: CPU units instantiate them
// with CpuBackend (a team of one thread per core, below; Thrust's sequential system), the thin .cu
// units with CudaBackend.
#pragma once

#include <thrust/for_each.h>
#include <thrust/host_vector.h>
#include <thrust/iterator/counting_iterator.h>
#include <thrust/system/cpp/execution_policy.h>
#include <cstdint>

#include "base/common.h"

namespace sheer {

enum class BackendKind { kCpu, kCuda };

struct CpuBackend {
  static constexpr BackendKind kKind = BackendKind::kCpu;
  template <class T>
  using Vector = thrust::host_vector<T>;
  static auto Policy() { return thrust::cpp::par; }  // the few Thrust calls on the CPU are small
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

namespace detail {
// The CPU team: one thread per core (SetThreadCount), the caller one of them, the others waiting
// for work spinning a while, then asleep. RunOnCpuTeam calls body(context, begin, end) over ranges
// that cover [0, n) once: one even share per thread (the same shares every call), or guided chunks
// (each thread takes the rest's share per thread as it comes free: a half, a quarter, ...). A call
// from inside a team's work, or while another thread's call runs, runs on its own thread.
using RangeBody = void (*)(void* context, int64_t begin, int64_t end);
void RunOnCpuTeam(int64_t n, bool even, RangeBody body, void* context);
// One team job of `phases` passes in order: pass p covers [0, items(context, p)) (which must not
// throw), one even share per thread, and every thread waits for the others after each pass.
using PhaseItems = int64_t (*)(void* context, int phase);
using PhaseBody = void (*)(void* context, int phase, int64_t begin, int64_t end);
void RunPhasesOnCpuTeam(int phases, PhaseItems items, PhaseBody body, void* context);

template <class F>
void RunRange(void* context, int64_t begin, int64_t end) {
  F& f = *static_cast<F*>(context);
  for (int64_t i = begin; i < end; ++i) f(i);
}
}  // namespace detail

// Runs f(i) for i in [0, n) on backend B. `description` names the stage for profiles. On the CPU,
// fewer than `team_from` items run on the calling thread: for a cheap step over few items,
// waking the team costs more than the work.
template <class B, class F>
void ParallelFor(const char* description, int64_t n, F f, int64_t team_from = 2) {
  (void)description;
  if (n <= 0) return;
  if constexpr (B::kKind == BackendKind::kCpu) {
    // Work items differ in cost (a ray through glass, a small root of a dense cloth), so chunks
    // go to whichever thread is free, large ones first.
    if (n < team_from)
      detail::RunRange<F>(&f, 0, n);
    else
      detail::RunOnCpuTeam(n, false, detail::RunRange<F>, &f);
  } else {
    (void)team_from;
    thrust::for_each_n(B::Policy(), thrust::counting_iterator<int64_t>(0), n, f);
  }
}

// ParallelFor for items of equal cost in a loop run many times a frame, or in passes that read
// what the pass before wrote (the kd-tree's large stage): on
// the CPU one even share of [0, n) per thread, the same share every call, since handing out
// guided chunks costs more there than any imbalance, and sends the data to the other core.
template <class B, class F>
void ParallelForEven(const char* description, int64_t n, F f) {
  if constexpr (B::kKind == BackendKind::kCpu) {
    if (n > 0) detail::RunOnCpuTeam(n, true, detail::RunRange<F>, &f);
  } else {
    ParallelFor<B>(description, n, f);
  }
}

// ParallelForEven over passes that each read what the one before wrote: for p in [0, phases) in
// order, f(p, i) for i in [0, items(p)). On the CPU it is one team job in which the threads meet
// after each pass (a phase of no items has no meeting): starting a job per pass sends the job and
// its arguments to the other core each time (0.05-0.2 us a cache line, as measured), a meeting only
// its arrival (the cloth's 265 passes a step). CPU only: a GPU runs a pass per launch.
template <class Items, class F>
void CpuPhases(int phases, Items items, F f) {
  struct Context {
    Items& items;
    F& f;
  } context{items, f};
  auto count = [](void* c, int p) -> int64_t { return static_cast<Context*>(c)->items(p); };
  auto body = [](void* c, int p, int64_t begin, int64_t end) {
    F& work = static_cast<Context*>(c)->f;
    for (int64_t i = begin; i < end; ++i) work(p, i);
  };
  detail::RunPhasesOnCpuTeam(phases, count, body, &context);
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
