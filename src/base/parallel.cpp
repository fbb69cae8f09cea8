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
    n_ = n;
    even_ = even;
    body_ = body;
    context_ = context;
    next_.store(0, std::memory_order_relaxed);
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

 private:
  // Thread `index`'s part of the job: its even share, or guided chunks until none are left.
  void Work(int index) {
    if (even_) {
      int64_t begin = n_ * index / threads_, end = n_ * (index + 1) / threads_;
      if (begin < end) body_(context_, begin, end);
      return;
    }
    int64_t begin = next_.load(std::memory_order_relaxed), count;
    for (;;) {
      do {
        int64_t rest = n_ - begin;
        if (rest <= 0) return;
        count = (rest + threads_ - 1) / threads_;
      } while (!next_.compare_exchange_weak(begin, begin + count, std::memory_order_relaxed));
      body_(context_, begin, begin + count);
      begin = next_.load(std::memory_order_relaxed);
    }
  }

  // Work, the first exception of any thread kept for the caller to throw once every thread is done.
  void WorkKeepingErrors(int index) {
    try {
      Work(index);
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex_);
      if (!error_) error_ = std::current_exception();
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
  // The job, written by the caller before generation_ moves
  int64_t n_ = 0;
  bool even_ = false;
  detail::RangeBody body_ = nullptr;
  void* context_ = nullptr;
  alignas(64) std::atomic<int64_t> next_{0};  // guided: the first index not handed out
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
