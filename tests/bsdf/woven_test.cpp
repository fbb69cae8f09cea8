// The woven cloth BSDF and the microfacet terms it is built from: normalisation, energy,
// reciprocity, and the closed forms of DESIGN.md section 4.
#include <gtest/gtest.h>

#include <cmath>

#include "base/parallel.h"
#include "base/rng.h"
#include "bsdf/albedo.h"
#include "bsdf/bsdf.h"
#include "bsdf/params.h"

namespace sheer {
namespace {

Vec3 Direction(float theta_deg, float phi_deg) {
  float t = theta_deg * kPi / 180, p = phi_deg * kPi / 180;
  return Vec3(sinf(t) * cosf(p), sinf(t) * sinf(p), cosf(t));
}

Vec3 UniformSphere(Rng& rng) {
  float z = 1 - 2 * rng.Uniform();
  float r = sqrtf(fmaxf(0.0f, 1 - z * z)), phi = 2 * kPi * rng.Uniform();
  return Vec3(r * cosf(phi), r * sinf(phi), z);
}

Material WhiteVoile() {
  Material m = DefaultVoile();
  m.color = Vec3(1);
  return m;
}

// Integral over one hemisphere (z > 0 or z < 0) of g(w) dw, on an n x n grid uniform in (theta, phi),
// rows in parallel.
template <class G>
double HemisphereIntegral(G g, bool lower, int n) {
  std::vector<double> rows(size_t(n), 0.0);
  double* out = rows.data();
  ParallelFor<CpuBackend>("test.integrate", n, [=](int64_t a) {
    float theta = 0.5f * kPi * (float(a) + 0.5f) / float(n);
    float z = cosf(theta), r = sinf(theta);
    double sum = 0;
    for (int b = 0; b < n; ++b) {
      float phi = 2 * kPi * (float(b) + 0.5f) / float(n);
      sum += g(Vec3(r * cosf(phi), r * sinf(phi), lower ? -z : z)) * r;
    }
    out[a] = sum;
  });
  double sum = 0;
  for (double v : rows) sum += v;
  return sum * (0.5 * kPi / n) * (2 * kPi / n);
}

TEST(Microfacet, GgxDistributionIsNormalised) {
  // Integral of D(m) cos(m) over the hemisphere = 1, in mu = cos(theta) with a fine midpoint rule.
  for (float r : {0.1f, 0.2f, 0.35f, 0.6f, 1.0f}) {
    float alpha = r * r;
    const int n = 1 << 21;
    double sum = 0;
    for (int i = 0; i < n; ++i) {
      double mu = (i + 0.5) / n;
      Vec3 m(float(std::sqrt(1 - mu * mu)), 0, float(mu));
      sum += GgxD(m, alpha) * mu;
    }
    EXPECT_NEAR(sum * 2 * kPi / n, 1.0, 2e-3) << "roughness " << r;
  }
}

TEST(Microfacet, VisibleNormalsAreNormalised) {
  // Integral of G1(wo) max(0, wo.m) D(m) / wo.z = 1: Smith's G1 matches the GGX D.
  for (float r : {0.3f, 0.6f, 1.0f})
    for (float theta : {0.0f, 45.0f, 80.0f}) {
      Vec3 wo = Direction(theta, 20);
      double integral = HemisphereIntegral([&](Vec3 m) { return VisibleNormalPdf(wo, m, r * r); }, false, 1024);
      EXPECT_NEAR(integral, 1.0, 1e-2) << "roughness " << r << ", theta " << theta;
    }
}

TEST(Woven, OpennessAtNormalIncidenceIsKt) {
  Material m = DefaultVoile();
  std::string problem = SetMaterialParameter(&m, "k_t", {0.3f});
  ASSERT_EQ(problem, "");
  EXPECT_NEAR(Openness(m.woven, Vec3(0, 0, 1)), 0.3f, 1e-5f);
  // Thick yarns close the gaps at grazing angles, along both yarn families.
  EXPECT_LT(Openness(m.woven, Direction(60, 0)), Openness(m.woven, Direction(30, 0)));
  EXPECT_LT(Openness(m.woven, Direction(60, 90)), Openness(m.woven, Direction(30, 90)));
  EXPECT_EQ(Openness(m.woven, Direction(89, 45)), 0.0f);
}

TEST(Woven, DeltaTransmissionAtNormalIncidence) {
  // Td(+z) = k_t + (1 - k_t) Tb0 with k_t = (1 - d_w)(1 - d_f), per channel.
  Material m = DefaultVoile();
  m.woven.warp_cover = 0.3f;
  m.woven.weft_cover = 0.5f;
  m.woven.tb0 = Vec3(0.2f, 0.5f, 0.9f);
  float kt = (1 - 0.3f) * (1 - 0.5f);
  Vec3 td = DeltaTransmission(m.woven, Vec3(0, 0, 1));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(td[c], kt + (1 - kt) * m.woven.tb0[c], 1e-6f) << "channel " << c;
  // Tb grows with the path length through the yarn: Tb(w) = Tb0^(1 / |w.z|).
  EXPECT_NEAR(ThroughYarn(m.woven, Direction(60, 0)).y, 0.25f, 1e-5f);
  // The straight-through lobe is what Specular() and ShadowTransmittance() report.
  Vec3 wo = Direction(35, 70);
  SpecularLobes lobes = Specular(m, wo);
  EXPECT_EQ(lobes.transmit_weight, DeltaTransmission(m.woven, wo));
  EXPECT_EQ(lobes.transmit_dir, -wo);
  EXPECT_EQ(lobes.reflect_weight, Vec3(0));
}

TEST(Woven, ShadowTransmittanceIsDeltaTransmission) {
  Material m = DefaultVoile();
  Rng rng(3);
  for (int i = 0; i < 100; ++i) {
    Vec3 w = UniformSphere(rng);
    EXPECT_EQ(ShadowTransmittance(m, w), DeltaTransmission(m.woven, w));
  }
}

// Single-scattering albedos E_R, E_T by brute-force quadrature of fR and fT.
void QuadratureAlbedo(const Material& m, Vec3 wo, double* e_r, double* e_t) {
  *e_r = HemisphereIntegral([&](Vec3 wi) { return GlossyReflection(m, wo, wi) * wi.z; }, false, 800);
  *e_t = HemisphereIntegral([&](Vec3 wi) { return RefractedTransmission(m, wo, wi) * -wi.z; }, true, 800);
}

TEST(Woven, SingleScatteringTableMatchesQuadrature) {
  // The checked-in table (and the Jacobians of its visible-normal estimator) against direct
  // integration of the lobes as EvalBsdf evaluates them.
  for (float r : {0.5f, 0.8f})
    for (float ior : {1.46f, 2.2f})
      for (float theta : {0.0f, 60.0f}) {
        Material m = DefaultVoile();
        m.roughness = r;
        m.ior = ior;
        Vec3 wo = Direction(theta, 0);
        double e_r, e_t;
        QuadratureAlbedo(m, wo, &e_r, &e_t);
        EXPECT_NEAR(TabulatedSingleScattering(wo.z, r, ior), e_r + e_t, 5e-3)
            << "r " << r << " ior " << ior << " theta " << theta;
      }
}

TEST(Woven, SingleScatteringTableIsFresh) {
  // Entries of src/bsdf/single_scattering_table.h recomputed (regenerate with `sheer bsdf table`).
  Rng rng(11);
  for (int n = 0; n < 12; ++n) {
    int i = int(rng.NextU32() % kSsMuCount), j = int(rng.NextU32() % kSsRoughnessCount),
        k = int(rng.NextU32() % kSsEtaCount);
    double e_r, e_t;
    SingleScatteringAlbedo(SsMuNode(i), SsRoughnessNode(j), SsEtaNode(k), 64, &e_r, &e_t);
    EXPECT_NEAR(TabulatedSingleScattering(SsMuNode(i), SsRoughnessNode(j), SsEtaNode(k)), e_r + e_t, 1e-4);
  }
}

TEST(Woven, LiteralWalterLobeGainsEnergyOursDoesNot) {
  // Walter's BTDF keeps the factor n2^2 of radiance entering a denser medium. Used literally for a
  // thin sheet between two air half-spaces it returns more energy than arrives; fT undoes it.
  for (float theta : {0.0f, 30.0f, 45.0f}) {
    Material m = WhiteVoile();
    m.roughness = 0.5f;
    m.ior = 1.46f;
    Vec3 wo = Direction(theta, 0);
    float eta = WovenEta(m);
    double ours = HemisphereIntegral([&](Vec3 wi) { return RefractedTransmission(m, wo, wi) * -wi.z; }, true, 800);
    double literal =
        HemisphereIntegral([&](Vec3 wi) { return eta * eta * RefractedTransmission(m, wo, wi) * -wi.z; }, true, 800);
    EXPECT_GT(literal, theta == 0 ? 1.8 : 1.2) << "theta " << theta;
    EXPECT_LE(ours, 1.0) << "theta " << theta;
    EXPECT_GT(ours, 0.6) << "theta " << theta;
  }
}

TEST(Woven, BodyScatteringReturnsWhatSingleScatteringLoses) {
  // For every wo, the albedo of fms is 1 - E_ss(wo): with fR and fT the lobes sum to 1.
  for (float r : {0.1f, 0.4f, 1.0f})
    for (float theta : {0.0f, 50.0f, 85.0f}) {
      Material m = WhiteVoile();
      m.roughness = r;
      m.woven.t_ms = 0.3f;
      Vec3 wo = Direction(theta, 10);
      double up = HemisphereIntegral([&](Vec3 wi) { return BodyScattering(m, wo, wi) * wi.z; }, false, 400);
      double down = HemisphereIntegral([&](Vec3 wi) { return BodyScattering(m, wo, wi) * -wi.z; }, true, 400);
      float lost = 1 - TabulatedSingleScattering(wo.z, r, m.ior);
      EXPECT_NEAR(up + down, lost, 2e-3) << "r " << r << " theta " << theta;
      EXPECT_NEAR(down / (up + down), 0.3, 1e-3) << "t_ms splits the body lobe";
    }
}

TEST(Woven, WhiteFurnaceIsOne) {
  // Colour 1 and nothing absorbed: every lobe together, the delta lobe included, returns all light
  // within 1 %. With Tb0 = 1 the yarn is clear (Td = 1); with flat yarns (s = 0) and Tb0 = 0, S is
  // the same for every direction and the scattering lobes carry the whole 1 - k_t.
  struct Case {
    float tb0, thickness, cover, roughness, ior;
    int64_t samples;
  };
  std::vector<Case> cases;
  for (float r : {0.1f, 0.4f, 1.0f})
    for (float ior : {1.25f, 1.6f}) {
      cases.push_back({1, 0.6f, 0.45f, r, ior, 1024});
      cases.push_back({0, 0, 0.45f, r, ior, 1 << 17});
    }
  for (float r : {0.35f, 1.0f}) cases.push_back({0, 0, 0.8f, r, 1.46f, 1 << 17});
  std::vector<Vec3> wo;
  for (float theta : {0.0f, 40.0f, 70.0f, 89.0f}) wo.push_back(Direction(theta, 25));
  for (const Case& c : cases) {
    Material m = WhiteVoile();
    m.roughness = c.roughness;
    m.ior = c.ior;
    m.woven.tb0 = Vec3(c.tb0);
    m.woven.thickness_ratio = c.thickness;
    m.woven.warp_cover = m.woven.weft_cover = c.cover;
    std::vector<Albedo> albedo = MeasureAlbedo<CpuBackend>(m, wo, c.samples);
    for (size_t i = 0; i < wo.size(); ++i)
      EXPECT_NEAR(Average(albedo[i].Total()), 1.0f, 0.01f)
          << "r " << c.roughness << " ior " << c.ior << " tb0 " << c.tb0 << " cover " << c.cover << " cos " << wo[i].z;
  }
}

Material RandomWoven(Rng& rng) {
  Material m = DefaultVoile();
  m.color = Vec3(rng.Uniform(), rng.Uniform(), rng.Uniform());
  if (rng.Uniform() < 0.5f) m.color = Vec3(1);
  m.roughness = 0.05f + 0.95f * rng.Uniform();
  m.ior = 1 + 2 * rng.Uniform();
  m.woven.warp_cover = 0.95f * rng.Uniform();
  m.woven.weft_cover = 0.95f * rng.Uniform();
  m.woven.thickness_ratio = 3 * rng.Uniform();
  m.woven.tb0 = Vec3(rng.Uniform(), rng.Uniform(), rng.Uniform());
  m.woven.t_ms = rng.Uniform();
  EXPECT_EQ(ValidateMaterial(m), "");
  return m;
}

TEST(Woven, AlbedoNeverAboveOne) {
  Rng rng(2024);
  std::vector<Vec3> wo = {Direction(0, 0), Direction(30, 40), Direction(60, 10), Direction(80, 70), Direction(89, 0)};
  for (int set = 0; set < 24; ++set) {
    Material m = RandomWoven(rng);
    std::vector<Albedo> albedo = MeasureAlbedo<CpuBackend>(m, wo, 1 << 15);
    for (size_t i = 0; i < wo.size(); ++i) {
      Vec3 total = albedo[i].Total();
      EXPECT_LE(MaxComponent(total), 1.01f) << "set " << set << " cos " << wo[i].z;
      EXPECT_GE(MinComponent(total), 0.0f);
    }
  }
}

TEST(Woven, ReciprocalLobes) {
  // fR, fms and S are reciprocal, so the reflection of the full BSDF is. fT is not: the viewer's
  // side is always the rough entry surface and the far side the flat exit, so swapping wo and wi
  // swaps the interfaces. The transmitted S fms part is reciprocal.
  Rng rng(5);
  for (int i = 0; i < 2000; ++i) {
    Material m = RandomWoven(rng);
    Vec3 wo = UniformSphere(rng), wi = UniformSphere(rng);
    wo.z = fabsf(wo.z);
    Vec3 wr(wi.x, wi.y, fabsf(wi.z));
    float scale = 1e-4f * (1 + GlossyReflection(m, wo, wr));
    EXPECT_NEAR(GlossyReflection(m, wo, wr), GlossyReflection(m, wr, wo), scale);
    EXPECT_NEAR(BodyScattering(m, wo, wr), BodyScattering(m, wr, wo), 1e-5f);
    Vec3 a = EvalBsdf(m, wo, wr), b = EvalBsdf(m, wr, wo);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], b[c], 1e-4f * (1 + a[c])) << "reflection, channel " << c;
    // Transmission wo -> wt (wt.z < 0) against -wt -> -wo: the body part.
    Vec3 wt(wi.x, wi.y, -fabsf(wi.z));
    EXPECT_NEAR(BodyScattering(m, wo, wt), BodyScattering(m, -wt, -wo), 1e-5f);
    Vec3 sa = ScatteringShare(m.woven, wo, wt), sb = ScatteringShare(m.woven, -wt, -wo);
    EXPECT_EQ(sa, sb);
  }
  // The rough entry and flat exit make fT non-reciprocal.
  Material m = WhiteVoile();
  Vec3 wo = Direction(20, 0), wt = Direction(180 - 60, 180);
  EXPECT_GT(fabsf(RefractedTransmission(m, wo, wt) - RefractedTransmission(m, -wt, -wo)),
            0.01f * RefractedTransmission(m, wo, wt));
}

TEST(Woven, TwoSided) {
  Material m = DefaultVoile();
  Rng rng(9);
  for (int i = 0; i < 200; ++i) {
    Vec3 wo = UniformSphere(rng), wi = UniformSphere(rng);
    EXPECT_EQ(EvalBsdf(m, wo, wi), EvalBsdf(m, -wo, -wi));
    EXPECT_EQ(PdfBsdf(m, wo, wi), PdfBsdf(m, -wo, -wi));
  }
}

TEST(Woven, AmbientIsKaTimesColour) {
  Material m = DefaultVoile();
  m.color = Vec3(0.2f, 0.4f, 0.8f);
  m.woven.k_a = 0.1f;
  Vec3 a = AmbientReflectance(m);
  EXPECT_NEAR(a.x, 0.02f, 1e-6f);
  EXPECT_NEAR(a.z, 0.08f, 1e-6f);
}

}  // namespace
}  // namespace sheer
