// The room's materials: Lambert, glossy, mirror and glass (exact Fresnel, Snell, total internal
// reflection), and the material parameters.
#include <gtest/gtest.h>

#include <cmath>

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

Material Make(MaterialType type, Vec3 color) {
  Material m;
  m.type = type;
  m.color = color;
  return m;
}

TEST(Glass, FresnelAt45DegreesIntoGlass) {
  // 45 degrees into n = 1.5: R_s = 0.0920134, R_p = 0.0084665 (R_p = R_s^2 at 45 degrees).
  double ci = std::cos(kPi / 4), si = std::sin(kPi / 4), st = si / 1.5, ct = std::sqrt(1 - st * st);
  double rs = std::pow((ci - 1.5 * ct) / (ci + 1.5 * ct), 2), rp = std::pow((1.5 * ci - ct) / (1.5 * ci + ct), 2);
  EXPECT_NEAR(rs, 0.0920134, 1e-6);
  EXPECT_NEAR(rp, 0.0084665, 1e-6);
  EXPECT_NEAR(FresnelDielectric(float(ci), 1.5f), 0.5 * (rs + rp), 1e-6);
  EXPECT_NEAR(FresnelDielectric(1, 1.5f), 0.04f, 1e-6f);
  EXPECT_NEAR(FresnelDielectric(0, 1.5f), 1.0f, 1e-6f);
}

TEST(Glass, SpecularFollowsSnellAndFresnel) {
  Material glass = Make(MaterialType::kGlass, Vec3(0.9f, 0.95f, 1.0f));
  glass.ior = 1.5f;
  Vec3 wo = Direction(45, 30);
  SpecularLobes lobes = Specular(glass, wo);
  float f = FresnelDielectric(wo.z, 1.5f);
  EXPECT_NEAR(lobes.reflect_weight.x, f, 1e-6f);
  EXPECT_NEAR(lobes.reflect_dir.x, -wo.x, 1e-6f);
  EXPECT_NEAR(lobes.reflect_dir.z, wo.z, 1e-6f);
  EXPECT_NEAR(lobes.transmit_weight.y, 0.95f * (1 - f), 1e-6f);
  Vec3 t = lobes.transmit_dir;
  EXPECT_NEAR(Length(t), 1.0f, 1e-5f);
  EXPECT_LT(t.z, 0);
  // Snell: sin(theta_t) = sin(45) / 1.5, in the plane of incidence on the far side.
  EXPECT_NEAR(std::sqrt(t.x * t.x + t.y * t.y), std::sin(kPi / 4) / 1.5f, 1e-5f);
  EXPECT_NEAR(t.y * wo.x - t.x * wo.y, 0.0f, 1e-6f);
  EXPECT_LT(t.x * wo.x + t.y * wo.y, 0);
  // Reflection and transmission of a clear glass share all the light.
  Material clear = Make(MaterialType::kGlass, Vec3(1));
  lobes = Specular(clear, wo);
  EXPECT_NEAR(lobes.reflect_weight.x + lobes.transmit_weight.x, 1.0f, 1e-6f);
}

TEST(Glass, TotalInternalReflectionPastTheCriticalAngle) {
  Material glass = Make(MaterialType::kGlass, Vec3(1));
  glass.ior = 1.5f;
  float critical = std::asin(1 / 1.5f) * 180 / kPi;  // 41.8 degrees
  // From inside (wo.z < 0) below the critical angle: refraction out with sin(t) = 1.5 sin(i).
  Vec3 inside = -Direction(30, 0);
  SpecularLobes lobes = Specular(glass, inside);
  EXPECT_GT(lobes.transmit_weight.x, 0.5f);
  EXPECT_GT(lobes.transmit_dir.z, 0);
  EXPECT_NEAR(std::fabs(lobes.transmit_dir.x), 1.5f * 0.5f, 1e-5f);
  // Past it: everything reflects, on the inside.
  for (float theta : {critical + 0.5f, 60.0f, 85.0f}) {
    Vec3 wo = -Direction(theta, 0);
    lobes = Specular(glass, wo);
    EXPECT_EQ(lobes.transmit_weight, Vec3(0)) << theta;
    EXPECT_EQ(lobes.reflect_weight, Vec3(1)) << theta;
    EXPECT_LT(lobes.reflect_dir.z, 0);
    BsdfSample s = SampleBsdf(glass, wo, 0.99f, 0.5f, 0.5f);
    EXPECT_TRUE(s.delta);
    EXPECT_LT(s.wi.z, 0) << "total internal reflection stays inside";
  }
}

TEST(Glass, ShadowsKeepTintTimesFresnelTransmission) {
  Material glass = Make(MaterialType::kGlass, Vec3(0.8f, 0.9f, 1.0f));
  Vec3 w = Direction(45, 0);
  float f = FresnelDielectric(w.z, glass.ior);
  Vec3 t = ShadowTransmittance(glass, w);
  EXPECT_NEAR(t.x, 0.8f * (1 - f), 1e-6f);
  EXPECT_EQ(ShadowTransmittance(glass, -w), t) << "a straight shadow ray sees no total internal reflection";
  for (MaterialType opaque : {MaterialType::kLambert, MaterialType::kGlossy, MaterialType::kMirror})
    EXPECT_EQ(ShadowTransmittance(Make(opaque, Vec3(1)), w), Vec3(0));
}

TEST(Materials, TransmitsNamesEveryMaterialThatShadowRaysCross) {
  // The tracer skips the shading frame of a surface Transmits() calls opaque; so no material it
  // calls opaque may pass light to a shadow ray from any side.
  for (MaterialType type : {MaterialType::kLambert, MaterialType::kGlossy, MaterialType::kMirror, MaterialType::kGlass,
                            MaterialType::kWoven}) {
    Material m = Make(type, Vec3(1));
    bool passes = false;
    for (float theta : {0.0f, 30.0f, 60.0f, 89.0f, 120.0f, 180.0f})
      passes = passes || MaxComponent(ShadowTransmittance(m, Direction(theta, 40))) > 0;
    EXPECT_EQ(Transmits(m), passes) << MaterialTypeName(type);
  }
}

TEST(Materials, HasSpecularLobesNamesEveryMaterialWithDeltaLobes) {
  // The tracer spawns no secondary ray from a material HasSpecularLobes() calls without; so none
  // of those may have a delta lobe of non-zero weight from any side.
  for (MaterialType type : {MaterialType::kLambert, MaterialType::kGlossy, MaterialType::kMirror, MaterialType::kGlass,
                            MaterialType::kWoven}) {
    Material m = Make(type, Vec3(1));
    bool lobes = false;
    for (float theta : {0.0f, 30.0f, 60.0f, 89.0f, 120.0f, 180.0f}) {
      SpecularLobes s = Specular(m, Direction(theta, 40));
      lobes = lobes || MaxComponent(s.reflect_weight) > 0 || MaxComponent(s.transmit_weight) > 0;
    }
    EXPECT_EQ(HasSpecularLobes(m), lobes) << MaterialTypeName(type);
  }
}

TEST(Materials, HasNonDeltaLobesNamesEveryMaterialThatEvalBsdfLights) {
  // The tracer casts no shadow ray from a material HasNonDeltaLobes() calls without; so EvalBsdf
  // of those must be 0 for every pair of directions.
  for (MaterialType type : {MaterialType::kLambert, MaterialType::kGlossy, MaterialType::kMirror, MaterialType::kGlass,
                            MaterialType::kWoven}) {
    Material m = Make(type, Vec3(1));
    m.specular = Vec3(0.5f);
    bool lit = false;
    for (float theta_o : {0.0f, 40.0f, 80.0f, 130.0f})
      for (float theta_i : {10.0f, 45.0f, 100.0f, 170.0f})
        lit = lit || MaxComponent(EvalBsdf(m, Direction(theta_o, 20), Direction(theta_i, 200))) > 0;
    EXPECT_EQ(HasNonDeltaLobes(m), lit) << MaterialTypeName(type);
  }
}

TEST(Mirror, ReflectsExactly) {
  Material mirror = Make(MaterialType::kMirror, Vec3(0.9f));
  Vec3 wo = Direction(33, 77);
  SpecularLobes lobes = Specular(mirror, wo);
  EXPECT_EQ(lobes.reflect_weight, Vec3(0.9f));
  EXPECT_NEAR(lobes.reflect_dir.x, -wo.x, 1e-7f);
  EXPECT_NEAR(lobes.reflect_dir.y, -wo.y, 1e-7f);
  EXPECT_NEAR(lobes.reflect_dir.z, wo.z, 1e-7f);
  EXPECT_EQ(lobes.transmit_weight, Vec3(0));
  EXPECT_EQ(EvalBsdf(mirror, wo, lobes.reflect_dir), Vec3(0)) << "the mirror has no non-delta part";
  EXPECT_EQ(AmbientReflectance(mirror), Vec3(0));
}

TEST(RoomMaterials, FurnaceOfLambertGlossyMirrorGlass) {
  // White room materials return all light; a glossy material never more than all of it.
  std::vector<Vec3> wo = {Direction(0, 0), Direction(40, 10), Direction(75, 0), Direction(89, 0)};
  Material lambert = Make(MaterialType::kLambert, Vec3(1));
  Material mirror = Make(MaterialType::kMirror, Vec3(1));
  Material glass = Make(MaterialType::kGlass, Vec3(1));
  for (const Material& m : {lambert, mirror, glass}) {
    std::vector<Albedo> albedo = MeasureAlbedo<CpuBackend>(m, wo, 20000);
    for (size_t i = 0; i < wo.size(); ++i)
      EXPECT_NEAR(Average(albedo[i].Total()), 1.0f, 0.01f) << MaterialTypeName(m.type) << " cos " << wo[i].z;
  }
  Rng rng(4);
  for (int set = 0; set < 12; ++set) {
    Material glossy = Make(MaterialType::kGlossy, Vec3(rng.Uniform(), rng.Uniform(), 1));
    glossy.specular = Vec3(rng.Uniform());
    glossy.roughness = 0.05f + 0.95f * rng.Uniform();
    std::vector<Albedo> albedo = MeasureAlbedo<CpuBackend>(glossy, wo, 20000);
    for (size_t i = 0; i < wo.size(); ++i) EXPECT_LE(MaxComponent(albedo[i].Total()), 1.01f) << "set " << set;
  }
}

TEST(RoomMaterials, LambertAndGlossyAreReciprocal) {
  Material glossy = Make(MaterialType::kGlossy, Vec3(0.5f));
  glossy.specular = Vec3(0.4f);
  glossy.roughness = 0.3f;
  Rng rng(8);
  for (int i = 0; i < 500; ++i) {
    Vec3 wo = Direction(89 * rng.Uniform(), 360 * rng.Uniform());
    Vec3 wi = Direction(89 * rng.Uniform(), 360 * rng.Uniform());
    Vec3 a = EvalBsdf(glossy, wo, wi), b = EvalBsdf(glossy, wi, wo);
    EXPECT_NEAR(a.x, b.x, 1e-4f * (1 + a.x));
  }
  EXPECT_NEAR(EvalBsdf(Make(MaterialType::kLambert, Vec3(0.5f)), Direction(10, 0), Direction(70, 90)).y, 0.5f / kPi,
              1e-7f);
}

TEST(Params, RejectOutOfRangeValues) {
  Material m = DefaultVoile();
  EXPECT_EQ(ValidateMaterial(m), "");
  EXPECT_NE(SetMaterialParameter(&m, "roughness", {7}), "");
  EXPECT_NE(SetMaterialParameter(&m, "t_ms", {-0.5f}), "");
  EXPECT_NE(SetMaterialParameter(&m, "tb0", {1.5f}), "");
  EXPECT_NE(SetMaterialParameter(&m, "warp_cover", {1}), "") << "a cover of 1 leaves no gaps";
  EXPECT_NE(SetMaterialParameter(&m, "colour", {1}), "") << "unknown keys are errors";
  EXPECT_EQ(ValidateMaterial(m), "") << "rejected values leave the material unchanged";
  m.woven.thickness_ratio = NAN;
  EXPECT_NE(ValidateMaterial(m), "");
  Material n = DefaultVoile();
  EXPECT_EQ(SetMaterialParameter(&n, "sigma", {0.5f}), "");
  EXPECT_NEAR(n.woven.tb0.x, std::exp(-0.5f), 1e-6f);
}

TEST(Params, DefaultVoileIsAThinWhiteVoile) {
  Material m = DefaultVoile();
  EXPECT_EQ(m.type, MaterialType::kWoven);
  EXPECT_GE(MinComponent(m.color), 0.9f);
  // More than half the light goes straight through at normal incidence.
  EXPECT_GT(Average(DeltaTransmission(m.woven, Vec3(0, 0, 1))), 0.5f);
}

}  // namespace
}  // namespace sheer
