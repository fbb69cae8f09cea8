#include <gtest/gtest.h>

#include "base/compact.h"
#include "base/parallel.h"
#include "base/rng.h"

namespace sheer {
namespace {

TEST(Parallel, ParallelForVisitsEveryIndexOnce) {
  const int n = 100003;
  std::vector<int> visits(n, 0);
  int* p = visits.data();
  ParallelFor<CpuBackend>("test.visit", n, [=](int64_t i) { p[i] += 1; });
  for (int i = 0; i < n; ++i) ASSERT_EQ(visits[i], 1) << "index " << i;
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

TEST(Parallel, CompactIndicesKeepsFlaggedInOrder) {
  for (uint32_t n : {0u, 1u, 7u, 1000u, 65537u}) {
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
