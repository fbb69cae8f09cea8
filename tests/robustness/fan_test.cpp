// Degenerate geometry at scale: a fan of a million thin triangles around one vertex. The Zhou
// builder must terminate with bounded duplication, and traversal must find the triangle under
// every ray, at the shared vertex too. About 15 s in Release on two busy cores (minutes under
// ASan), so it is disabled in CI; scripts/long-run.sh runs it (tests/kdtree checks a 100k fan).
#include <gtest/gtest.h>

#include <cmath>

#include "kdtree/kdtree.h"
#include "kdtree/kdtree_test_util.h"

namespace sheer {
namespace {

using test::TestMesh;

// A cone-shaped fan: apex at the origin, rim on the unit circle at z = 0.1.
Triangles Fan(int n) {
  Triangles t;
  t.reserve(size_t(n));
  for (int i = 0; i < n; ++i) {
    double a0 = 2 * M_PI * i / n, a1 = 2 * M_PI * (i + 1) / n;
    AddTriangle(&t, Vec3(0, 0, 0), Vec3(float(cos(a0)), float(sin(a0)), 0.1f),
                Vec3(float(cos(a1)), float(sin(a1)), 0.1f));
  }
  return t;
}

TEST(DegenerateGeometry, DISABLED_MillionTriangleFanBuildsBoundedAndTracesRight) {
  const int n = 1000000;
  Triangles t = Fan(n);
  TestMesh mesh(t);
  KdTree<CpuBackend> tree;
  ZhouBuilder<CpuBackend> builder;
  builder.Build(mesh.View(), &tree);
  EXPECT_EQ(tree.stats.triangles, uint32_t(n));
  EXPECT_LT(tree.stats.refs_per_triangle, 8.0) << "runaway duplication";
  EXPECT_LE(tree.stats.depth, uint32_t(kMaxTreeDepth));

  // The fan covers the unit disk once seen from above: a ray straight down at angle phi and
  // radius r hits triangle floor(phi / (2 pi) * n) at height 0.1 r (a neighbour on a shared edge)
  int misses = 0, wrong = 0;
  const int rays = 4000;
  for (int k = 0; k < rays; ++k) {
    double phi = 2 * M_PI * (k + 0.37) / rays, r = 0.05 + 0.9 * ((k * 7919) % rays) / double(rays);
    Ray ray{Vec3(float(r * cos(phi)), float(r * sin(phi)), 1), Vec3(0, 0, -1)};
    Hit hit;
    if (!IntersectClosest(tree.View(), mesh.View(), ray, 0, kInfinity, &hit)) {
      ++misses;
      continue;
    }
    long expected = long(phi / (2 * M_PI) * n);
    long d = std::labs(long(hit.tri) - expected);
    // Slivers 6e-6 wide: float barycentrics put t within 1e-3 of the plane
    if (std::min(d, n - d) > 1 || std::fabs(hit.t - (1 - 0.1 * r)) > 1e-3) ++wrong;
  }
  EXPECT_EQ(misses, 0);
  EXPECT_EQ(wrong, 0);

  // Straight down onto the shared vertex, and grazing along the rim's plane from outside
  Hit apex;
  EXPECT_TRUE(IntersectClosest(tree.View(), mesh.View(), Ray{Vec3(0, 0, 1), Vec3(0, 0, -1)}, 0, kInfinity, &apex));
  EXPECT_NEAR(apex.t, 1.0f, 1e-5f);
  Hit grazing;
  EXPECT_FALSE(
      IntersectClosest(tree.View(), mesh.View(), Ray{Vec3(-2, 0, 0.2f), Vec3(1, 0, 0)}, 0, kInfinity, &grazing));
}

}  // namespace
}  // namespace sheer
