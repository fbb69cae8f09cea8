#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "kdtree/watertight4.h"
#include "kdtree_test_util.h"

namespace sheer::test {
namespace {

bool SameBits(float a, float b) { return std::memcmp(&a, &b, sizeof(a)) == 0; }

// The batched test (four-wide in SSE on the CPU) answers exactly what the scalar test answers,
// lane by lane and bit for bit, for every batch size, including rays through edges and vertices
// (the lanes that take the double-precision fallback).
TEST(Watertight, BatchGivesTheScalarAnswersBitForBit) {
  Triangles t;
  AddGrid(&t, Vec3(-1, -1, 0), Vec3(2, 0, 0), Vec3(0, 2, 0), 8, 8);
  Rng rng(11);
  for (int i = 0; i < 64; ++i) {
    Vec3 c = RandomIn(rng, Aabb(Vec3(-1), Vec3(1)));
    AddTriangle(&t, c + RandomDirection(rng) * 0.5f, c + RandomDirection(rng) * 0.5f, c + RandomDirection(rng) * 0.5f);
  }
  AddTriangle(&t, Vec3(0.1f, 0.2f, 0.3f), Vec3(0.1f, 0.2f, 0.3f), Vec3(0.4f, 0.2f, 0.3f));  // degenerate
  std::vector<LeafTriangle> leaf;
  for (size_t i = 0; i < t.size(); ++i) leaf.push_back(MakeLeafTriangle(t.p0[i], t.p1[i], t.p2[i], uint32_t(i)));
  GatheredLeafTriangles leaf_tris{leaf.data()};

  std::vector<Ray> rays = TestRays(t, 300, 300, 12);
  // Axis-aligned rays through the grid's vertices and edges: edge functions exactly zero
  for (int i = 0; i <= 8; ++i)
    for (int j = 0; j <= 16; ++j)
      rays.push_back({Vec3(-1 + 0.25f * float(i), -1 + 0.125f * float(j), 2), Vec3(0, 0, -1)});
  rays.push_back({Vec3(0.5f), Vec3(0)});  // no direction: hits nothing

  int crossings = 0, misses = 0;
  for (const Ray& ray : rays) {
    WatertightRay wray = MakeWatertightRay(ray);
    for (uint32_t first = 0; first < leaf.size(); ++first) {
      for (int n = 1; n <= kLeafBatch; ++n) {
        uint32_t refs[kLeafBatch];
        for (int i = 0; i < n; ++i) refs[i] = (first + uint32_t(i) * 7) % uint32_t(leaf.size());
        BatchCrossings<kLeafBatch> batch, one;
        uint32_t a = LineCrossesTriangles(wray, leaf_tris, refs, n, &batch);
        uint32_t b = LineCrossesTrianglesOneByOne(wray, leaf_tris, refs, n, &one);
        ASSERT_EQ(a, b) << "ray " << &ray - rays.data() << ", triangles from " << first << ", n " << n;
        for (int i = 0; i < n; ++i) {
          if (!(b >> i & 1)) {
            misses++;
            continue;
          }
          crossings++;
          EXPECT_TRUE(SameBits(batch.t[i], one.t[i]) && SameBits(batch.b1[i], one.b1[i]) &&
                      SameBits(batch.b2[i], one.b2[i]))
              << "lane " << i << ": t " << batch.t[i] << " vs " << one.t[i];
        }
      }
    }
  }
  EXPECT_GT(crossings, 1000);
  EXPECT_GT(misses, 1000);
}

// Direction components too small to invert (the inverse is infinite), with origins on the
// tree's split planes: the walk still finds the brute-force closest hits.
TEST(Watertight, TinyDirectionComponentsOnSplitPlanes) {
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
