#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

#include "base/compact.h"
#include "base/parallel.h"
#include "base/rng.h"

namespace sheer {
namespace {

TEST(Parallel, ParallelForVisitsEveryIndexOnce) {
  for (int threads : {1, 2, 3, 8})
    for (int n : {1, 2, 7, 6400, 100003}) {
      SetThreadCount(threads);
      std::vector<int> visits(size_t(n), 0);
      int* p = visits.data();
      ParallelFor<CpuBackend>("test.visit", n, [=](int64_t i) { p[i] += 1; });
      for (int i = 0; i < n; ++i) ASSERT_EQ(visits[size_t(i)], 1) << "index " << i << " of " << n;
    }
  SetThreadCount(0);
}

// A ParallelFor inside another's items runs on the item's thread; every inner index still comes once.
TEST(Parallel, NestedParallelForVisitsEveryIndexOnce) {
  SetThreadCount(2);
  const int outer = 64, inner = 1000;
  std::vector<int> visits(outer * inner, 0);
  int* p = visits.data();
  ParallelFor<CpuBackend>("test.outer", outer, [=](int64_t o) {
    ParallelForEven<CpuBackend>("test.inner", inner, [=](int64_t i) { p[o * inner + i] += 1; });
  });
  for (int i = 0; i < outer * inner; ++i) ASSERT_EQ(visits[size_t(i)], 1) << "index " << i;
  SetThreadCount(0);
}

// Two threads calling at once (one of them runs its loop alone), and a team woken after its
// workers fell asleep: every index once, no call left waiting.
TEST(Parallel, ConcurrentCallersAndSleepingWorkers) {
  SetThreadCount(2);
  const int n = 200000;
  std::vector<int> a(n, 0), b(n, 0);
  auto run = [n](int* p) {
    for (int round = 0; round < 20; ++round) ParallelFor<CpuBackend>("test.concurrent", n, [=](int64_t i) { p[i]++; });
  };
  std::thread other(run, b.data());
  run(a.data());
  other.join();
  for (int i = 0; i < n; ++i) ASSERT_TRUE(a[size_t(i)] == 20 && b[size_t(i)] == 20) << "index " << i;
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // the worker sleeps after 0.5 ms
  int* p = a.data();
  ParallelForEven<CpuBackend>("test.after_sleep", n, [=](int64_t i) { p[i]++; });
  for (int i = 0; i < n; ++i) ASSERT_EQ(a[size_t(i)], 21) << "index " << i;
  SetThreadCount(0);
}

// An exception in any thread's items reaches the caller once every thread is done, and the team
// runs the next loop as before.
TEST(Parallel, ExceptionsReachTheCaller) {
  SetThreadCount(2);
  for (int64_t throwing : {int64_t(0), int64_t(99999)})
    EXPECT_THROW(ParallelFor<CpuBackend>("test.throw", 100000,
                                         [=](int64_t i) {
                                           if (i == throwing) throw std::runtime_error("item");
                                         }),
                 std::runtime_error);
  std::vector<int> visits(1000, 0);
  int* p = visits.data();
  ParallelForEven<CpuBackend>("test.after_throw", 1000, [=](int64_t i) { p[i]++; });
  for (int v : visits) ASSERT_EQ(v, 1);
  SetThreadCount(0);
}

TEST(Parallel, CountIfCountsEveryBlock) {
  for (int threads : {1, 2})
    for (int64_t n : {0, 1, 8191, 8192, 8193, 100003, 1000003}) {
      SetThreadCount(threads);
      uint32_t expected = 0;
      for (int64_t i = 0; i < n; ++i) expected += i % 3 == 0 || i == n - 1;
      EXPECT_EQ(CountIf<CpuBackend>(n, [=](int64_t i) { return i % 3 == 0 || i == n - 1; }), expected) << n;
    }
  SetThreadCount(0);
}

TEST(Parallel, ParallelForEvenVisitsEveryIndexOnce) {
  for (int threads : {1, 2, 3})
    for (int n : {0, 1, 7, 6400, 100003}) {
      SetThreadCount(threads);
      std::vector<int> visits(size_t(n), 0);
      int* p = visits.data();
      ParallelForEven<CpuBackend>("test.visit_even", n, [=](int64_t i) { p[i] += 1; });
      for (int i = 0; i < n; ++i) ASSERT_EQ(visits[size_t(i)], 1) << "index " << i << " of " << n;
    }
  SetThreadCount(0);
}

// Every pass of CpuPhases sees all that the pass before wrote, on whichever thread: pass p writes
// p + 1 to every item, and each item first reads an item far from its own, which holds the last
// pass's value (or this pass's, where it came first).
// Passes of no items and a throw from either end of a pass, on 1, 2, 3 and 8 threads, and nested.
TEST(Parallel, CpuPhasesRunInOrderAndSeeThePassBefore) {
  for (int threads : {1, 2, 3, 8}) {
    SetThreadCount(threads);
    const int64_t n = 6400;
    const int phases = 300;
    std::vector<int> value(n, 0), visits(n, 0);
    std::atomic<int> stale{0};
    auto items = [&](int p) -> int64_t { return p % 7 == 3 ? 0 : n; };
    CpuPhases(phases, items, [&](int p, int64_t i) {
      int before = value[size_t((i * 7919 + n / 2) % n)], last = p - 1;
      while (last >= 0 && items(last) == 0) --last;
      if (before != last + 1 && before != p + 1) stale++;
      value[size_t(i)] = p + 1;
      visits[size_t(i)]++;
    });
    EXPECT_EQ(stale.load(), 0) << threads << " threads";
    int full = 0;
    for (int p = 0; p < phases; ++p) full += items(p) > 0;
    for (int64_t i = 0; i < n; ++i) ASSERT_EQ(visits[size_t(i)], full) << "item " << i << ", " << threads << " threads";
    for (int64_t throwing : {int64_t(0), n - 1})
      EXPECT_THROW(CpuPhases(
                       8, [&](int) { return n; },
                       [&](int p, int64_t i) {
                         if (p == 5 && i == throwing) throw std::runtime_error("item");
                       }),
                   std::runtime_error);
  }
  SetThreadCount(2);
  std::vector<int> nested(64 * 100, 0);
  int* q = nested.data();
  ParallelFor<CpuBackend>("test.outer", 64, [=](int64_t o) {
    CpuPhases(
        3, [](int) { return int64_t(100); }, [=](int, int64_t i) { q[o * 100 + i]++; });
  });
  for (int v : nested) ASSERT_EQ(v, 3);
  SetThreadCount(0);
}

TEST(Parallel, CompactIndicesKeepsFlaggedInOrder) {
  for (uint32_t n : {0u, 1u, 7u, 1000u, 65537u, 1000003u}) {
    Rng rng(n);
    std::vector<uint32_t> flags(n), offsets(n + 1), out(n, 0xffffffffu);
    std::vector<uint32_t> expected;
    for (uint32_t i = 0; i < n; ++i) {
      flags[i] = rng.Uniform() < 0.3f;
      if (flags[i]) expected.push_back(i);
    }
    uint32_t count = CompactIndices<CpuBackend>(flags.data(), n, offsets.data(), out.data());
    ASSERT_EQ(count, expected.size()) << "n = " << n;
    for (uint32_t i = 0; i < count; ++i) ASSERT_EQ(out[i], expected[i]);
  }
}

TEST(Parallel, CompactionIsTheSameForOneAndTwoThreads) {
  const uint32_t n = 50000;
  std::vector<uint32_t> flags(n);
  Rng rng(7);
  for (auto& f : flags) f = rng.NextU32() & 1;
  std::vector<uint32_t> results[2];
  for (int threads : {1, 2}) {
    SetThreadCount(threads);
    std::vector<uint32_t> offsets(n + 1), out(n);
    out.resize(CompactIndices<CpuBackend>(flags.data(), n, offsets.data(), out.data()));
    results[threads - 1] = out;
  }
  SetThreadCount(0);
  EXPECT_EQ(results[0], results[1]);
}

TEST(Parallel, CudaRequestFallsBackToCpuWithoutDevice) {
  if (CudaDeviceCount() > 0) GTEST_SKIP() << "a CUDA device is present";
  EXPECT_EQ(ChooseBackend("cuda"), BackendKind::kCpu);
  EXPECT_EQ(ChooseBackend("cpu"), BackendKind::kCpu);
  EXPECT_THROW(ChooseBackend("vulkan"), std::runtime_error);
}

}  // namespace
}  // namespace sheer
