// BSDF throughput: evaluations and samples per second of the woven cloth and a glossy material,
// one thread, over fixed random direction pairs.
#include <benchmark/benchmark.h>

#include <vector>

#include "base/rng.h"
#include "bsdf/bsdf.h"
#include "bsdf/params.h"

namespace sheer {
namespace {

std::vector<Vec3> Directions(int n, uint64_t seed) {
  Rng rng(seed);
  std::vector<Vec3> d(static_cast<size_t>(n));
  for (Vec3& w : d) {
    float z = 1 - 2 * rng.Uniform(), phi = 2 * kPi * rng.Uniform(), r = sqrtf(fmaxf(0.0f, 1 - z * z));
    w = Vec3(r * cosf(phi), r * sinf(phi), z);
  }
  return d;
}

Material Glossy() {
  Material m;
  m.type = MaterialType::kGlossy;
  m.specular = Vec3(0.4f);
  return m;
}

void EvalBench(benchmark::State& state, const Material& m) {
  std::vector<Vec3> wo = Directions(4096, 1), wi = Directions(4096, 2);
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(EvalBsdf(m, wo[i & 4095], wi[i & 4095]));
    ++i;
  }
  state.SetItemsProcessed(int64_t(state.iterations()));
}

void SampleBench(benchmark::State& state, const Material& m) {
  std::vector<Vec3> wo = Directions(4096, 1);
  Rng rng(3);
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(SampleBsdf(m, wo[i & 4095], rng.Uniform(), rng.Uniform(), rng.Uniform()));
    ++i;
  }
  state.SetItemsProcessed(int64_t(state.iterations()));
}

void BM_EvalWoven(benchmark::State& state) { EvalBench(state, DefaultVoile()); }
void BM_SampleWoven(benchmark::State& state) { SampleBench(state, DefaultVoile()); }
void BM_EvalGlossy(benchmark::State& state) { EvalBench(state, Glossy()); }
void BM_SampleGlossy(benchmark::State& state) { SampleBench(state, Glossy()); }

BENCHMARK(BM_EvalWoven);
BENCHMARK(BM_SampleWoven);
BENCHMARK(BM_EvalGlossy);
BENCHMARK(BM_SampleGlossy);

}  // namespace
}  // namespace sheer
