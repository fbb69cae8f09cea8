#include <gtest/gtest.h>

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
