// Importance sampling of every material: the sampled weight is f cos / pdf, PdfBsdf is the density
// the sampler draws from (a chi-square test on an equal-area grid, as Mitsuba and Nori do).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "base/parallel.h"
#include "base/rng.h"
#include "bsdf/bsdf.h"
#include "bsdf/params.h"

namespace sheer {
namespace {

Vec3 Direction(float theta_deg, float phi_deg) {
  float t = theta_deg * kPi / 180, p = phi_deg * kPi / 180;
  return Vec3(sinf(t) * cosf(p), sinf(t) * sinf(p), cosf(t));
}

// Regularised upper incomplete gamma Q(a, x) (series and continued fraction).
double GammaQ(double a, double x) {
  if (x <= 0) return 1;
  double gln = std::lgamma(a);
  if (x < a + 1) {
    double ap = a, sum = 1 / a, del = sum;
    for (int n = 0; n < 10000 && std::fabs(del) > std::fabs(sum) * 1e-15; ++n) {
      ap += 1;
      del *= x / ap;
      sum += del;
    }
    return 1 - sum * std::exp(-x + a * std::log(x) - gln);
  }
  double b = x + 1 - a, c = 1e300, d = 1 / b, h = d;
  for (int i = 1; i < 10000; ++i) {
    double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::fabs(d) < 1e-300) d = 1e-300;
    c = b + an / c;
    if (std::fabs(c) < 1e-300) c = 1e-300;
    d = 1 / d;
    double del = d * c;
    h *= del;
    if (std::fabs(del - 1) < 1e-15) break;
  }
  return std::exp(-x + a * std::log(x) - gln) * h;
}

struct Config {
  const char* name;
  Material material;
  float theta;
};

Material Woven(float roughness, Vec3 color = Vec3(0.95f)) {
  Material m = DefaultVoile();
  m.roughness = roughness;
  m.color = color;
  return m;
}

std::vector<Config> Configs() {
  Material glossy;
  glossy.type = MaterialType::kGlossy;
  glossy.color = Vec3(0.6f);
  glossy.specular = Vec3(0.5f);
  glossy.roughness = 0.4f;
  Material lambert;
  lambert.color = Vec3(0.7f);
  Material thick = Woven(0.5f);
  thick.woven.thickness_ratio = 2;
  thick.woven.t_ms = 0.2f;
  return {{"woven r 0.35 at 10", Woven(0.35f), 10},
          {"woven r 0.5 at 45", Woven(0.5f), 45},
          {"woven r 0.3 at 75", Woven(0.3f), 75},
          {"woven r 1 at 60", Woven(1.0f), 60},
          {"coloured woven r 0.6 at 30", Woven(0.6f, Vec3(0.9f, 0.5f, 0.2f)), 30},
          {"thick woven r 0.5 at 55, back side", thick, 180 - 55},
          {"glossy r 0.4 at 50", glossy, 50},
          {"lambert at 20", lambert, 20}};
}

TEST(Sampling, WeightIsFCosOverPdf) {
  for (const Config& c : Configs()) {
    Vec3 wo = Direction(c.theta, 15);
    Rng rng(1);
    for (int i = 0; i < 20000; ++i) {
      BsdfSample s = SampleBsdf(c.material, wo, rng.Uniform(), rng.Uniform(), rng.Uniform());
      if (!(s.pdf > 0)) continue;
      ASSERT_TRUE(IsFinite(s.weight)) << c.name;
      if (s.delta) {
        ASSERT_EQ(s.wi, -wo);
        Vec3 td = DeltaTransmission(c.material.woven, wo);
        ASSERT_NEAR(s.weight.x * s.pdf, td.x, 1e-5f) << c.name;
        continue;
      }
      float pdf = PdfBsdf(c.material, wo, s.wi);
      ASSERT_NEAR(s.pdf, pdf, 1e-4f * pdf) << c.name;
      Vec3 expected = EvalBsdf(c.material, wo, s.wi) * (fabsf(s.wi.z) / pdf);
      for (int ch = 0; ch < 3; ++ch) ASSERT_NEAR(s.weight[ch], expected[ch], 1e-4f * (1 + expected[ch])) << c.name;
    }
  }
}

TEST(Sampling, ChiSquareOnEqualAreaGrid) {
  // 1e6 samples per configuration into an equal-area grid over the sphere (uniform in z and phi)
  // plus one cell for the delta lobe; expected counts integrate PdfBsdf over each cell. Cells
  // expecting fewer than 5 are pooled. alpha = 0.01 with the Sidak correction over configurations.
  const int nz = 40, nphi = 80, sub = 10, cells = nz * nphi;
  const int64_t n = 1000000;
  std::vector<Config> configs = Configs();
  const double alpha = 1 - std::pow(1 - 0.01, 1.0 / double(configs.size()));
  for (const Config& c : configs) {
    Material m = c.material;
    Vec3 wo = Direction(c.theta, 15);
    // Sample: each draw lands in a cell, the delta cell (cells), or nowhere (a failed sample).
    std::vector<int> cell_of(size_t(n), -1);
    int* out = cell_of.data();
    ParallelFor<CpuBackend>("test.sample", n, [=](int64_t i) {
      Rng rng(uint64_t(i), 7);
      BsdfSample s = SampleBsdf(m, wo, rng.Uniform(), rng.Uniform(), rng.Uniform());
      if (!(s.pdf > 0)) return;
      if (s.delta) {
        out[i] = cells;
        return;
      }
      int iz = std::min(nz - 1, int((s.wi.z + 1) * 0.5f * nz));
      float phi = std::atan2(s.wi.y, s.wi.x);
      if (phi < 0) phi += 2 * kPi;
      int ip = std::min(nphi - 1, int(phi / (2 * kPi) * nphi));
      out[i] = iz * nphi + ip;
    });
    std::vector<double> observed(cells + 1, 0), expected(cells + 1, 0);
    for (int v : cell_of)
      if (v >= 0) observed[size_t(v)] += 1;
    // Expected counts by a sub x sub midpoint rule in each cell.
    double* e = expected.data();
    ParallelFor<CpuBackend>("test.integrate", cells, [=](int64_t cell) {
      int iz = int(cell / nphi), ip = int(cell % nphi);
      double sum = 0;
      for (int a = 0; a < sub; ++a)
        for (int b = 0; b < sub; ++b) {
          float z = -1 + 2 * (float(iz) + (float(a) + 0.5f) / sub) / nz;
          float phi = 2 * kPi * (float(ip) + (float(b) + 0.5f) / sub) / nphi;
          float r = sqrtf(fmaxf(0.0f, 1 - z * z));
          sum += PdfBsdf(m, wo, Vec3(r * cosf(phi), r * sinf(phi), z));
        }
      e[cell] = sum / (sub * sub) * (4 * kPi / cells) * double(n);
    });
    if (m.type == MaterialType::kWoven) {
      Vec3 up = wo.z < 0 ? -wo : wo;
      expected[cells] = WovenSamplingWeights(m, up).delta * double(n);
    }
    // Pool and sum.
    double chi2 = 0, pool_o = 0, pool_e = 0;
    int bins = 0;
    for (int i = 0; i <= cells; ++i) {
      if (expected[size_t(i)] == 0 && observed[size_t(i)] > 0) {
        ADD_FAILURE() << c.name << ": " << observed[size_t(i)] << " samples in cell " << i << " where the pdf is 0";
        continue;
      }
      if (expected[size_t(i)] < 5) {
        pool_o += observed[size_t(i)];
        pool_e += expected[size_t(i)];
        continue;
      }
      double d = observed[size_t(i)] - expected[size_t(i)];
      chi2 += d * d / expected[size_t(i)];
      ++bins;
    }
    if (pool_e >= 5) {
      chi2 += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
      ++bins;
    }
    double p = GammaQ(0.5 * (bins - 1), 0.5 * chi2);
    EXPECT_GT(p, alpha) << c.name << ": chi2 " << chi2 << " over " << bins << " bins";
  }
}

}  // namespace
}  // namespace sheer
