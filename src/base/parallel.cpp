#include "base/parallel.h"

#include <omp.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "base/error.h"

namespace sheer {

namespace {

inline void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

// How long an idle worker spins for the next job before it sleeps: longer than the serial gaps of
// a frame (a stage's bookkeeping between passes), short enough not to burn a core for nothing. With
// OMP_WAIT_POLICY=passive (as OpenMP reads it) workers sleep at once, for programs that share the
// cores with others (the tests run side by side).
std::chrono::microseconds SpinBeforeSleep() {
  const char* policy = std::getenv("OMP_WAIT_POLICY");
  bool passive = policy && (std::strcmp(policy, "passive") == 0 || std::strcmp(policy, "PASSIVE") == 0);
  return std::chrono::microseconds(passive ? 0 : 500);
}

thread_local bool t_in_team = false;

// A job goes to the workers by a release-increment of `generation`, which each worker watches;
// the caller takes a share too and then waits for `unfinished` to reach 0. A worker that has
// seen no job for SpinBeforeSleep() sleeps on `wake` until the generation moves (counted in
// `sleepers`, so a caller notifies only when someone sleeps).
class CpuTeam {
 public:
  explicit CpuTeam(int threads) : threads_(threads), spin_(SpinBeforeSleep()) {
    for (int index = 1; index < threads_; ++index) workers_.emplace_back([this, index] { WorkerLoop(index); });
  }
  ~CpuTeam() {
    stop_.store(true);
    {
      std::lock_guard<std::mutex> lock(sleep_mutex_);
      wake_.notify_all();
    }
    for (std::thread& w : workers_) w.join();
  }
  int Size() const { return threads_; }

  void Run(int64_t n, bool even, detail::RangeBody body, void* context) {
    if (threads_ == 1 || t_in_team || busy_.exchange(true, std::memory_order_acquire)) {
      body(context, 0, n);
      return;
    }
    Start(Job{n, even, body, 0, nullptr, nullptr, context});
  }

  void RunPhases(int phases, detail::PhaseItems items, detail::PhaseBody body, void* context) {
    if (threads_ == 1 || t_in_team || busy_.exchange(true, std::memory_order_acquire)) {
      for (int p = 0; p < phases; ++p) body(context, p, 0, items(context, p));
      return;
    }
    Start(Job{0, true, nullptr, phases, items, body, context});
  }

 private:
  // A loop over [0, n) (range_body), or `phases` passes (phase_items, phase_body).
  struct Job {
    int64_t n;
    bool even;
    detail::RangeBody range_body;
    int phases;
    detail::PhaseItems phase_items;
    detail::PhaseBody phase_body;
    void* context;
  };

  // Hands the job to the workers, takes the caller's share, waits for theirs; rethrows the first exception.
  void Start(const Job& job) {
    job_ = job;
    next_.store(0, std::memory_order_relaxed);
    met_.store(0, std::memory_order_relaxed);
    failed_.store(false, std::memory_order_relaxed);
    unfinished_.store(threads_ - 1, std::memory_order_relaxed);
    generation_.fetch_add(1);  // seq_cst, before reading sleepers_ (see WorkerLoop)
    if (sleepers_.load() > 0) {
      std::lock_guard<std::mutex> lock(sleep_mutex_);
      wake_.notify_all();
    }
    t_in_team = true;
    WorkKeepingErrors(0);
    t_in_team = false;
    while (unfinished_.load(std::memory_order_acquire) != 0) CpuRelax();
    std::exception_ptr error = error_;
    error_ = nullptr;
    busy_.store(false, std::memory_order_release);
    if (error) std::rethrow_exception(error);
  }

  // Thread `index`'s part of a loop: its even share, or guided chunks until none are left.
  void Work(int index) {
    const Job& job = job_;
    if (job.even) {
      int64_t begin = job.n * index / threads_, end = job.n * (index + 1) / threads_;
      if (begin < end) job.range_body(job.context, begin, end);
      return;
    }
    int64_t begin = next_.load(std::memory_order_relaxed), count;
    for (;;) {
      do {
        int64_t rest = job.n - begin;
        if (rest <= 0) return;
        count = (rest + threads_ - 1) / threads_;
      } while (!next_.compare_exchange_weak(begin, begin + count, std::memory_order_relaxed));
      job.range_body(job.context, begin, begin + count);
      begin = next_.load(std::memory_order_relaxed);
    }
  }

  // Thread `index`'s part of phased passes: its even share of each, then the meeting of all
  // threads (met_ counts the arrivals, so the k-th meeting is over at threads * k). A phase of
  // no items has no meeting, as every thread sees. After an exception the phases run empty.
  void WorkPhases(int index) {
    const Job& job = job_;
    int64_t meetings = 0;
    for (int p = 0; p < job.phases; ++p) {
      int64_t n = job.phase_items(job.context, p);
      if (n <= 0) continue;
      int64_t begin = n * index / threads_, end = n * (index + 1) / threads_;
      if (begin < end && !failed_.load(std::memory_order_relaxed)) {
        try {
          job.phase_body(job.context, p, begin, end);
        } catch (...) {
          KeepError();
        }
      }
      met_.fetch_add(1, std::memory_order_acq_rel);
      int64_t all = threads_ * ++meetings;
      for (int spin = 0; met_.load(std::memory_order_acquire) < all; ++spin) {
        CpuRelax();
        // More threads than cores, or cores shared with other programs: let the late ones run
        if (spin >= (spin_.count() == 0 ? 64 : 4096)) std::this_thread::yield();
      }
    }
  }

  void KeepError() {
    std::lock_guard<std::mutex> lock(error_mutex_);
    if (!error_) error_ = std::current_exception();
    failed_.store(true, std::memory_order_relaxed);
  }

  // Work or WorkPhases, the first exception of any thread kept for the caller to throw once every
  // thread is done.
  void WorkKeepingErrors(int index) {
    try {
      if (job_.phases > 0)
        WorkPhases(index);
      else
        Work(index);
    } catch (...) {
      KeepError();
    }
  }

  void WorkerLoop(int index) {
    t_in_team = true;
    uint64_t seen = 0;
    for (;;) {
      uint64_t job;
      auto idle_since = std::chrono::steady_clock::now();
      for (int spin = 0; (job = generation_.load(std::memory_order_acquire)) == seen; ++spin) {
        if (stop_.load(std::memory_order_relaxed)) return;
        CpuRelax();
        if (spin_.count() > 0 && (spin % 256 != 255 || std::chrono::steady_clock::now() - idle_since < spin_)) continue;
        // Asleep: the caller's increment of generation_ and its read of sleepers_ are ordered
        // with this increment of sleepers_ and the read of generation_ below (all seq_cst), so
        // either the caller sees a sleeper and notifies, or the wait's test sees the new job
        std::unique_lock<std::mutex> lock(sleep_mutex_);
        sleepers_.fetch_add(1);
        wake_.wait(lock, [&] { return generation_.load() != seen || stop_.load(); });
        sleepers_.fetch_sub(1);
        idle_since = std::chrono::steady_clock::now();
      }
      seen = job;
      WorkKeepingErrors(index);
      unfinished_.fetch_sub(1, std::memory_order_release);
    }
  }

  const int threads_;
  const std::chrono::microseconds spin_;  // SpinBeforeSleep
  std::vector<std::thread> workers_;
  Job job_{};                                 // written by the caller before generation_ moves
  alignas(64) std::atomic<int64_t> next_{0};  // guided: the first index not handed out
  alignas(64) std::atomic<int64_t> met_{0};   // phases: arrivals at the meetings so far
  std::atomic<bool> failed_{false};           // phases: an exception was kept
  alignas(64) std::atomic<uint64_t> generation_{0};
  alignas(64) std::atomic<int> unfinished_{0};  // workers still in the job
  std::atomic<int> sleepers_{0};
  std::atomic<bool> stop_{false}, busy_{false};
  std::mutex sleep_mutex_;
  std::condition_variable wake_;
  std::mutex error_mutex_;
  std::exception_ptr error_;
};

int g_threads = 0;
std::unique_ptr<CpuTeam> g_team;
std::mutex g_team_mutex;

CpuTeam& Team() {
  std::lock_guard<std::mutex> lock(g_team_mutex);
  if (!g_team) g_team = std::make_unique<CpuTeam>(ThreadCount());
  return *g_team;
}

}  // namespace

namespace detail {
void RunOnCpuTeam(int64_t n, bool even, RangeBody body, void* context) { Team().Run(n, even, body, context); }
void RunPhasesOnCpuTeam(int phases, PhaseItems items, PhaseBody body, void* context) {
  Team().RunPhases(phases, items, body, context);
}
}  // namespace detail

int SetThreadCount(int threads) {
  if (threads < 0) throw Error("--threads must be 0 (all cores) or more, got " + std::to_string(threads));
  g_threads = threads > 0 ? threads : omp_get_num_procs();
  std::lock_guard<std::mutex> lock(g_team_mutex);
  if (!g_team || g_team->Size() != g_threads) {
    g_team.reset();
    g_team = std::make_unique<CpuTeam>(g_threads);
  }
  return g_threads;
}

// Without SetThreadCount: OMP_NUM_THREADS where set, else the cores (as OpenMP counts them).
int ThreadCount() { return g_threads > 0 ? g_threads : omp_get_max_threads(); }

#if !SHEER_HAS_CUDA
bool CudaBackendBuilt() { return false; }
int CudaDeviceCount() { return 0; }
#endif

BackendKind ChooseBackend(const char* requested) {
  if (std::strcmp(requested, "cpu") == 0) return BackendKind::kCpu;
  if (std::strcmp(requested, "cuda") != 0)
    throw Error(std::string("unknown backend '") + requested + "' (expected cpu or cuda)");
  if (!CudaBackendBuilt()) {
    std::fprintf(stderr, "sheer: this build has no CUDA backend (nvcc was not found); using the CPU\n");
    return BackendKind::kCpu;
  }
  if (CudaDeviceCount() == 0) {
    std::fprintf(stderr, "sheer: no CUDA device found; using the CPU\n");
    return BackendKind::kCpu;
  }
  return BackendKind::kCuda;
}

const char* BackendName(BackendKind kind) { return kind == BackendKind::kCuda ? "cuda" : "cpu"; }

}  // namespace sheer
