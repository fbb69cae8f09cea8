#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "kdtree_test_util.h"

namespace sheer::test {
namespace {

// Direction components too small to invert (the inverse is infinite), with origins on the
// scene's bounding faces and on the tree's split planes: the walk still finds the brute-force
// closest hits (a product with the inverse made 0 * inf = NaN of an origin on a face).
TEST(Traverse, TinyDirectionComponentsOnSplitPlanes) {
  Triangles t;
  AddGrid(&t, Vec3(-1, -1, 0), Vec3(2, 0, 0), Vec3(0, 2, 0), 16, 16);
  AddGrid(&t, Vec3(-1, 0, -1), Vec3(2, 0, 0), Vec3(0, 0, 2), 16, 16);
  TestMesh mesh(t);
  KdTree<CpuBackend> tree;
  ZhouBuilder<CpuBackend> builder;
  builder.Build(mesh.View(), &tree);
  std::vector<Ray> rays;
  Rng rng(13);
  const float tiny = 1e-40f;  // a denormal: 1 / tiny overflows to infinity
  for (int i = 0; i < 400; ++i) {
    float x = -1 + 2.0f * float(rng.NextU32() % 17) / 16, y = -1 + 2.0f * float(rng.NextU32() % 17) / 16;
    float s = i % 2 ? 1.0f : -1.0f;
    rays.push_back({Vec3(x, y, 1.5f * s), Vec3(tiny * s, -tiny * s, -s)});
    rays.push_back({Vec3(x, 1.5f * s, y), Vec3(-tiny, -s, tiny)});
    rays.push_back({Vec3(x, y, 0), Vec3(tiny, tiny, i % 2 ? tiny : -tiny)});
    rays.push_back({Vec3(x, 0, y), Vec3(1, tiny * s, 0)});
  }
  ValidationResult r = CompareWithBruteForce(tree.View(), mesh.View(), rays);
  EXPECT_EQ(r.mismatches, 0) << r.first;
  EXPECT_GT(r.hits, 400);
}

}  // namespace
}  // namespace sheer::test

namespace sheer::test {
namespace {

// Two translucent sheets (z = 1 and 2) before an opaque wall (z = 3), rays from the origin toward
// +z; the wall's triangles come after the sheets'.
struct ShadowScene {
  Triangles t;
  uint32_t sheet_end = 0;  // triangles below: sheets
  std::unique_ptr<TestMesh> mesh;
  KdTree<CpuBackend> tree;
  ShadowScene() {
    AddGrid(&t, Vec3(-1, -1, 1), Vec3(2, 0, 0), Vec3(0, 2, 0), 8, 8);
    AddGrid(&t, Vec3(-1, -1, 2), Vec3(2, 0, 0), Vec3(0, 2, 0), 8, 8);
    sheet_end = uint32_t(t.size());
    AddGrid(&t, Vec3(-4, -4, 3), Vec3(8, 0, 0), Vec3(0, 8, 0), 4, 4);
    mesh = std::make_unique<TestMesh>(t);
    ZhouBuilder<CpuBackend> builder;
    builder.Build(mesh->View(), &tree);
  }
  // Transmittance of a sheet 0.5 (and 0.25 in green), the wall 0
  auto Surface() const {
    uint32_t end = sheet_end;
    return [=](const Hit& h) { return h.tri < end ? Vec3(0.5f, 0.25f, 1.0f) : Vec3(0.0f); };
  }
  // The first leaf reference of a triangle the ray's line crosses (watertight test), among [lo, hi)
  uint32_t RefCrossedBy(const Ray& ray, uint32_t lo, uint32_t hi, bool crossed) const {
    WatertightRay w = MakeWatertightRay(ray);
    for (uint32_t ref = 0; ref < uint32_t(tree.indices.size()); ++ref) {
      uint32_t tri = tree.indices[ref];
      if (tri < lo || tri >= hi) continue;
      float th, b1, b2;
      LeafTriangle lt = MakeLeafTriangle(mesh->host.p0[tri], mesh->host.p1[tri], mesh->host.p2[tri], tri);
      if (LineCrossesTriangle(w, lt, &th, &b1, &b2) == crossed) return ref;
    }
    return kNoTriangle;
  }
};

// Every case a cached occluder can meet gives the answer of the walk without one: an opaque
// triangle the ray crosses, a translucent one, an opaque one the ray misses, and an opaque one
// beyond the light.
TEST(Traverse, ShadowCacheGivesTheWalksAnswer) {
  ShadowScene s;
  auto surface = s.Surface();
  uint32_t all = uint32_t(s.t.size());
  Ray ray{Vec3(0.1f, 0.2f, 0), Vec3(0.05f, -0.1f, 1)};
  Vec3 through_sheets(0.25f, 0.0625f, 1.0f);
  ASSERT_EQ(Transmittance(s.tree.View(), s.mesh->View(), ray, 2.5f, surface), through_sheets);
  ASSERT_EQ(Transmittance(s.tree.View(), s.mesh->View(), ray, 10.0f, surface), Vec3(0.0f));

  // The walk names the wall triangle that stopped it
  uint32_t occluder = kNoTriangle;
  EXPECT_EQ(Transmittance(s.tree.View(), s.mesh->View(), ray, 10.0f, surface, &occluder), Vec3(0.0f));
  ASSERT_NE(occluder, kNoTriangle);
  EXPECT_GE(s.tree.indices[occluder], s.sheet_end);
  // A light between the sheets and the wall leaves it unnamed
  uint32_t none = kNoTriangle;
  EXPECT_EQ(Transmittance(s.tree.View(), s.mesh->View(), ray, 2.5f, surface, &none), through_sheets);
  EXPECT_EQ(none, kNoTriangle);

  // Opaque and crossed: 0 at once, and the cache keeps it
  uint32_t wall_crossed = s.RefCrossedBy(ray, s.sheet_end, all, true);
  uint32_t cache = wall_crossed;
  EXPECT_EQ(Transmittance(s.tree.View(), s.mesh->View(), ray, 10.0f, surface, &cache), Vec3(0.0f));
  EXPECT_EQ(cache, wall_crossed);
  // Translucent and crossed: the product of both sheets, not 0
  cache = s.RefCrossedBy(ray, 0, s.sheet_end, true);
  ASSERT_NE(cache, kNoTriangle);
  EXPECT_EQ(Transmittance(s.tree.View(), s.mesh->View(), ray, 2.5f, surface, &cache), through_sheets);
  // Opaque and missed: the walk finds the wall triangle the ray crosses and caches that one
  cache = s.RefCrossedBy(ray, s.sheet_end, all, false);
  ASSERT_NE(cache, kNoTriangle);
  EXPECT_EQ(Transmittance(s.tree.View(), s.mesh->View(), ray, 10.0f, surface, &cache), Vec3(0.0f));
  EXPECT_EQ(s.tree.indices[cache], s.tree.indices[wall_crossed]);
  // Opaque and crossed, but beyond the light: the sheets' product
  cache = wall_crossed;
  EXPECT_EQ(Transmittance(s.tree.View(), s.mesh->View(), ray, 2.5f, surface, &cache), through_sheets);
  EXPECT_EQ(cache, wall_crossed);
  // Opaque, but behind the ray's origin: nothing lies ahead
  Ray back{Vec3(0.1f, 0.2f, 4), Vec3(0.05f, -0.1f, 1)};
  cache = s.RefCrossedBy(back, s.sheet_end, all, true);
  ASSERT_NE(cache, kNoTriangle);
  EXPECT_EQ(Transmittance(s.tree.View(), s.mesh->View(), back, 10.0f, surface, &cache), Vec3(1.0f));
}

// However many translucent layers lie before it, an opaque wall blocks the light (the premise of
// the shadow cache): 300 sheets of transmittance 0.99, then the wall.
TEST(Traverse, OpaqueWallBehindManyLayersBlocks) {
  Triangles t;
  const int layers = 300;
  for (int i = 0; i < layers; ++i) AddGrid(&t, Vec3(-1, -1, 1 + 0.01f * i), Vec3(2, 0, 0), Vec3(0, 2, 0), 1, 1);
  uint32_t wall = uint32_t(t.size());
  AddGrid(&t, Vec3(-1, -1, 5), Vec3(2, 0, 0), Vec3(0, 2, 0), 1, 1);
  TestMesh mesh(t);
  KdTree<CpuBackend> tree;
  ZhouBuilder<CpuBackend> builder;
  builder.Build(mesh.View(), &tree);
  auto surface = [=](const Hit& h) { return h.tri < wall ? Vec3(0.99f) : Vec3(0.0f); };
  Ray ray{Vec3(0.1f, 0.2f, 0), Vec3(0, 0, 1)};
  Vec3 tr = Transmittance(tree.View(), mesh.View(), ray, 4.5f, surface);
  EXPECT_NEAR(tr.x, std::pow(0.99, layers), 1e-4);
  EXPECT_EQ(Transmittance(tree.View(), mesh.View(), ray, 6.0f, surface), Vec3(0.0f));
}

}  // namespace
}  // namespace sheer::test
