// The third-party models load (skipped where the models folder is absent).
#include <gtest/gtest.h>

#include "scene_test_util.h"

namespace sheer {
namespace {

struct Cornell {
  const char* file;
  size_t triangles;  // 0: not checked
  bool emitter;      // the Glossy boxes' MTL files lack their `light` material
};

TEST(Models, EveryCornellBoxLoadsLit) {
  const Cornell boxes[] = {{"CornellBox-Original.obj", 36, true},      {"CornellBox-Mirror.obj", 36, true},
                           {"CornellBox-Empty-CO.obj", 12, true},      {"CornellBox-Empty-RG.obj", 12, true},
                           {"CornellBox-Empty-Squashed.obj", 0, true}, {"CornellBox-Empty-White.obj", 12, true},
                           {"CornellBox-Glossy.obj", 0, false},        {"CornellBox-Glossy-Floor.obj", 0, false},
                           {"CornellBox-Sphere.obj", 0, true},         {"CornellBox-Water.obj", 0, true}};
  for (const Cornell& box : boxes) {
    SCOPED_TRACE(box.file);
    SHEER_REQUIRE_MODEL(path, std::string("cornell-box/") + box.file);
    testing::internal::CaptureStderr();
    Scene s = LoadObjScene(path);
    std::string warnings = testing::internal::GetCapturedStderr();
    if (box.triangles) {
      EXPECT_EQ(s.triangles.size(), box.triangles);
    }
    EXPECT_GT(s.triangles.size(), 10u);
    for (size_t i = 0; i < s.triangles.size(); ++i) ASSERT_LT(s.triangles.material[i], s.materials.size());
    ASSERT_GE(s.lights.size(), 1u);
    for (const PointLight& light : s.lights) EXPECT_GT(MinComponent(light.intensity), 0);
    if (!box.emitter) {
      EXPECT_TRUE(test::Contains(warnings, "material 'light' is not defined"));
      EXPECT_EQ(s.lights[0].position, s.camera.position) << "a head light instead";
      continue;
    }
    EXPECT_EQ(warnings.find("not defined"), std::string::npos) << warnings;
    // The emitter is kept and lights the box from just inside it
    bool emits = false;
    for (const Material& m : s.materials) emits |= MaxComponent(m.emission) > 0;
    EXPECT_TRUE(emits);
    Aabb bounds = s.Bounds();
    for (const PointLight& light : s.lights) {
      EXPECT_LT(light.position.y, bounds.hi.y);
      EXPECT_GT(light.position.y, bounds.Center().y);
      EXPECT_GT(light.position.x, bounds.lo.x);
      EXPECT_LT(light.position.x, bounds.hi.x);
    }
  }
}

TEST(Models, CornellOriginalMaterials) {
  SHEER_REQUIRE_MODEL(path, "cornell-box/CornellBox-Original.obj");
  Scene s = LoadObjScene(path);
  ASSERT_EQ(s.lights.size(), 1u);
  // The light quad's area is about 0.47 x 0.38 at y = 1.98; Ke = 17 12 4
  EXPECT_NEAR(s.lights[0].position.y, 1.98f, 0.05f);
  EXPECT_NEAR(s.lights[0].intensity.x / s.lights[0].intensity.z, 17.0f / 4.0f, 1e-3f);
  bool red = false;
  for (size_t i = 0; i < s.materials.size(); ++i)
    if (s.material_names[i] == "leftWall") {
      red = true;
      EXPECT_EQ(s.materials[i].color, Vec3(0.63f, 0.065f, 0.05f));
      EXPECT_EQ(s.materials[i].type, MaterialType::kLambert);
    }
  EXPECT_TRUE(red);
}

TEST(Models, CornellMirrorAndWaterMaterials) {
  SHEER_REQUIRE_MODEL(mirror_path, "cornell-box/CornellBox-Mirror.obj");
  Scene mirror = LoadObjScene(mirror_path);
  int mirrors = 0;
  for (const Material& m : mirror.materials) mirrors += m.type == MaterialType::kMirror;
  EXPECT_GE(mirrors, 1);
  SHEER_REQUIRE_MODEL(water_path, "cornell-box/CornellBox-Water.obj");
  Scene water = LoadObjScene(water_path);
  bool glass = false;
  for (const Material& m : water.materials) glass |= m.type == MaterialType::kGlass && m.ior == 1.33f;
  EXPECT_TRUE(glass);
}

TEST(Models, BunnyHasEveryTriangle) {
  SHEER_REQUIRE_MODEL(path, "bunny/stanford-bunny.obj");
  Scene s = LoadObjScene(path);
  EXPECT_EQ(s.triangles.size(), 69451u);
  ASSERT_EQ(s.lights.size(), 1u) << "a head light";
  Aabb b = s.Bounds();
  EXPECT_GT(s.camera.position.z, b.hi.z);
  EXPECT_EQ(s.camera.target, b.Center());
}

TEST(Models, HolodeckLoadsWithTexturedMaterials) {
  SHEER_REQUIRE_MODEL(path, "holodeck/holodeck.obj");
  testing::internal::CaptureStderr();
  Scene s = LoadObjScene(path);
  testing::internal::GetCapturedStderr();
  // 2,109 faces, 4,015 triangles as fans; some are zero-area, or quads with a repeated or
  // collinear corner, which need one triangle, not two
  EXPECT_GE(s.triangles.size(), 3950u);
  EXPECT_LE(s.triangles.size(), 4015u);
  // No area is lost: the faces' projected area (Newell's method, computed offline) is 1,715,590.1;
  // the triangles of the few non-planar quads add a little
  EXPECT_GE(test::TotalArea(s), 1715590.1 * (1 - 1e-6));
  EXPECT_LE(test::TotalArea(s), 1715590.1 * (1 + 2e-5));
  EXPECT_GE(s.materials.size(), 6u);
  EXPECT_EQ(s.lights.size(), 2u) << "its light and its screens emit";
}

}  // namespace
}  // namespace sheer
