#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "base/parallel.h"
#include "kdtree/kdtree.h"
#include "kdtree/synthetic.h"
#include "kdtree/traverse.h"
#include "kdtree_test_util.h"
#include "scene/load.h"
#include "test_support.h"

namespace sheer::test {
namespace {

struct Built {
  KdTree<CpuBackend> zhou, reference;
};

Built BuildBoth(const TestMesh& mesh, bool reference = true, bool perfect_splits = false) {
  Built b;
  ZhouBuilder<CpuBackend> builder;
  builder.perfect_splits = perfect_splits;
  builder.Build(mesh.View(), &b.zhou);
  if (reference) BuildReferenceKdTree(mesh.View(), &b.reference);
  return b;
}

// Every triangle with a non-empty box appears in at least one leaf.
void ExpectEveryTriangleInALeaf(const KdTree<CpuBackend>& tree, uint32_t triangles) {
  std::vector<bool> seen(triangles, false);
  for (uint32_t i : tree.indices) {
    ASSERT_LT(i, triangles);
    seen[i] = true;
  }
  EXPECT_EQ(std::count(seen.begin(), seen.end(), false), 0);
}

void ExpectMatchesBruteForce(const TestMesh& mesh, const std::vector<Ray>& rays, bool reference = true) {
  Built b = BuildBoth(mesh, reference);
  ExpectEveryTriangleInALeaf(b.zhou, mesh.View().count);
  ValidationResult z = CompareWithBruteForce(b.zhou.View(), mesh.View(), rays);
  EXPECT_EQ(z.mismatches, 0) << "Zhou tree, first: " << z.first;
  EXPECT_GT(z.hits, 0);
  if (reference) {
    ExpectEveryTriangleInALeaf(b.reference, mesh.View().count);
    ValidationResult r = CompareWithBruteForce(b.reference.View(), mesh.View(), rays);
    EXPECT_EQ(r.mismatches, 0) << "reference tree, first: " << r.first;
  }
}

TEST(KdTree, FlatCurtainInAnAxisPlane) {
  Triangles t;
  AddGrid(&t, Vec3(-1, -1, 0), Vec3(2, 0, 0), Vec3(0, 2, 0), 48, 40);
  TestMesh mesh(t);
  std::vector<Ray> rays = TestRays(t, 1500, 1500, 1);
  // Rays exactly at grid vertices from both sides, and rays lying in the plane itself
  Rng rng(2);
  for (int i = 0; i < 500; ++i) {
    Vec3 target(-1 + 2.0f * float(rng.NextU32() % 49) / 48, -1 + 2.0f * float(rng.NextU32() % 41) / 40, 0);
    Vec3 o(2 * rng.Uniform() - 1, 2 * rng.Uniform() - 1, i % 2 ? 1.0f : -1.0f);
    rays.push_back({o, target - o});
    rays.push_back({Vec3(o.x, o.y, 0), Vec3(rng.Uniform() - 0.5f, rng.Uniform() - 0.5f, 0)});
    rays.push_back({Vec3(target.x, target.y, 0), Vec3(0, 0, i % 2 ? 1.0f : -1.0f)});
  }
  ExpectMatchesBruteForce(mesh, rays);
}

TEST(KdTree, RandomTriangleSoup) {
  Triangles t;
  Rng rng(3);
  for (int i = 0; i < 4000; ++i) {
    Vec3 c = RandomIn(rng, Aabb(Vec3(-5), Vec3(5)));
    float size = 0.02f + 2.0f * rng.Uniform() * rng.Uniform() * rng.Uniform();
    AddTriangle(&t, c + RandomDirection(rng) * size, c + RandomDirection(rng) * size, c + RandomDirection(rng) * size);
  }
  TestMesh mesh(t);
  ExpectMatchesBruteForce(mesh, TestRays(t, 2000, 1500, 4));
}

TEST(KdTree, SubdividedCubeWithCoplanarTouchingFaces) {
  Triangles t;
  AddTouchingGridCubes(&t, 12);
  TestMesh mesh(t);
  ExpectMatchesBruteForce(mesh, TestRays(t, 1500, 2500, 5));
}

TEST(KdTree, ModelsMatchBruteForce) {
  for (const char* name :
       {"cornell-box/CornellBox-Original.obj", "cornell-box/CornellBox-Sphere.obj", "holodeck/holodeck.obj"}) {
    SHEER_REQUIRE_MODEL(path, name);
    Scene scene = LoadScene(path);
    TestMesh mesh(scene.triangles);
    ExpectMatchesBruteForce(mesh, TestRays(scene.triangles, 1000, 1000, 6));
  }
}

TEST(KdTree, BunnyMatchesBruteForce) {
  SHEER_REQUIRE_MODEL(path, "bunny/stanford-bunny.obj");
  Scene scene = LoadScene(path);
  TestMesh mesh(scene.triangles);
  // Brute force over 69k triangles is the slow part: a few hundred rays
  ExpectMatchesBruteForce(mesh, TestRays(scene.triangles, 150, 150, 7), false);
}

TEST(KdTree, NoTriangles) {
  TestMesh mesh{Triangles()};
  Built b = BuildBoth(mesh);
  EXPECT_EQ(b.zhou.stats.nodes, 1u);
  Hit hit;
  EXPECT_FALSE(IntersectClosest(b.zhou.View(), mesh.View(), {Vec3(0), Vec3(0, 0, 1)}, 0, kInfinity, &hit));
  EXPECT_FALSE(IntersectClosest(b.reference.View(), mesh.View(), {Vec3(0), Vec3(0, 0, 1)}, 0, kInfinity, &hit));
}

TEST(KdTree, SingleTriangle) {
  Triangles t;
  AddTriangle(&t, Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0));
  TestMesh mesh(t);
  ExpectMatchesBruteForce(mesh, TestRays(t, 500, 500, 8));
  Built b = BuildBoth(mesh);
  Hit hit;
  ASSERT_TRUE(
      IntersectClosest(b.zhou.View(), mesh.View(), {Vec3(0.25f, 0.25f, 1), Vec3(0, 0, -1)}, 0, kInfinity, &hit));
  EXPECT_EQ(hit.t, 1.0f);
  EXPECT_EQ(hit.tri, 0u);
}

TEST(KdTree, AllTrianglesIdentical) {
  Triangles t;
  for (int i = 0; i < 3000; ++i) AddTriangle(&t, Vec3(0, 0, 0), Vec3(1, 0.2f, 0.1f), Vec3(0.3f, 1, 0.5f));
  TestMesh mesh(t);
  ExpectMatchesBruteForce(mesh, TestRays(t, 300, 300, 9));
}

TEST(KdTree, AllTrianglesInOnePlane) {
  Triangles t;
  Rng rng(10);
  for (int i = 0; i < 3000; ++i) {
    Vec3 c(4 * rng.Uniform() - 2, 4 * rng.Uniform() - 2, 0.5f);
    Vec3 a = c + Vec3(rng.Uniform() - 0.5f, rng.Uniform() - 0.5f, 0) * 0.4f;
    Vec3 b = c + Vec3(rng.Uniform() - 0.5f, rng.Uniform() - 0.5f, 0) * 0.4f;
    Vec3 d = c + Vec3(rng.Uniform() - 0.5f, rng.Uniform() - 0.5f, 0) * 0.4f;
    AddTriangle(&t, a, b, d);
  }
  TestMesh mesh(t);
  ExpectMatchesBruteForce(mesh, TestRays(t, 1500, 1500, 11));
}

TEST(KdTree, HundredThousandTriangleFanTerminatesAndIsCorrect) {
  Triangles t;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    float a0 = 2 * kPi * i / n, a1 = 2 * kPi * (i + 1) / n;
    AddTriangle(&t, Vec3(0, 0, 0), Vec3(cosf(a0), sinf(a0), 0.1f), Vec3(cosf(a1), sinf(a1), 0.1f));
  }
  TestMesh mesh(t);
  KdTree<CpuBackend> tree;
  ZhouBuilder<CpuBackend> builder;
  builder.Build(mesh.View(), &tree);
  // Bounded duplication, and hits equal brute force (also right at the shared vertex)
  EXPECT_LT(tree.stats.refs_per_triangle, 8.0);
  std::vector<Ray> rays = TestRays(t, 60, 60, 12);
  rays.push_back({Vec3(0.001f, 0.002f, 1), Vec3(-0.001f, -0.002f, -1)});
  ValidationResult r = CompareWithBruteForce(tree.View(), mesh.View(), rays);
  EXPECT_EQ(r.mismatches, 0) << r.first;
}

TEST(KdTree, SameTreeForOneAndTwoThreads) {
  Triangles t;
  AddGrid(&t, Vec3(-1, 0, 0), Vec3(2, 0, 0.3f), Vec3(0, 2, 0), 60, 50);
  Rng rng(13);
  for (int i = 0; i < 2000; ++i) {
    Vec3 c = RandomIn(rng, Aabb(Vec3(-2), Vec3(2)));
    AddTriangle(&t, c, c + RandomDirection(rng) * 0.3f, c + RandomDirection(rng) * 0.3f);
  }
  TestMesh mesh(t);
  for (bool perfect_splits : {false, true}) {
    KdTree<CpuBackend> trees[2];
    for (int threads : {1, 2}) {
      SetThreadCount(threads);
      ZhouBuilder<CpuBackend> builder;
      builder.perfect_splits = perfect_splits;
      builder.Build(mesh.View(), &trees[threads - 1]);
    }
    SetThreadCount(0);
    ASSERT_EQ(trees[0].nodes.size(), trees[1].nodes.size());
    ASSERT_EQ(trees[0].indices.size(), trees[1].indices.size());
    for (size_t i = 0; i < trees[0].nodes.size(); ++i) {
      ASSERT_EQ(trees[0].nodes[i].bits, trees[1].nodes[i].bits) << "node " << i << ", perfect " << perfect_splits;
      ASSERT_EQ(trees[0].nodes[i].data, trees[1].nodes[i].data) << "node " << i << ", perfect " << perfect_splits;
    }
    EXPECT_TRUE(trees[0].indices == trees[1].indices);
  }
}

// The frame loop builds without the shape statistics: the same tree, its node count and stage
// times still reported, the shape left at zero rather than stale.
TEST(KdTree, ShapeStatisticsOffBuildsTheSameTree) {
  Triangles t;
  AddGrid(&t, Vec3(-1, 0, 0), Vec3(2, 0, 0.4f), Vec3(0, 2, 0), 50, 40);
  TestMesh mesh(t);
  KdTree<CpuBackend> with, without;
  ZhouBuilder<CpuBackend> builder;
  builder.Build(mesh.View(), &with);
  builder.shape_statistics = false;
  builder.Build(mesh.View(), &without);
  ASSERT_EQ(with.nodes.size(), without.nodes.size());
  for (size_t i = 0; i < with.nodes.size(); ++i) {
    ASSERT_EQ(with.nodes[i].bits, without.nodes[i].bits) << "node " << i;
    ASSERT_EQ(with.nodes[i].data, without.nodes[i].data) << "node " << i;
  }
  EXPECT_TRUE(with.indices == without.indices);
  EXPECT_EQ(without.stats.nodes, uint32_t(with.nodes.size()));
  EXPECT_EQ(without.stats.small_roots, with.stats.small_roots);
  EXPECT_GT(with.stats.sah_cost, 0);
  EXPECT_GT(with.stats.leaves, 0u);
  EXPECT_EQ(without.stats.sah_cost, 0);
  EXPECT_EQ(without.stats.leaves, 0u);
  EXPECT_EQ(without.stats.references, 0u);
}

TEST(KdTree, RebuildReusesBuffersAndGivesTheSameTree) {
  Triangles t;
  AddGrid(&t, Vec3(-1, 0, 0), Vec3(2, 0, 0.5f), Vec3(0, 2, 0), 80, 80);
  TestMesh mesh(t);
  ZhouBuilder<CpuBackend> builder;
  KdTree<CpuBackend> tree;
  builder.Build(mesh.View(), &tree);
  std::vector<KdNode> first(tree.nodes.begin(), tree.nodes.end());
  const KdNode* storage = Data(tree.nodes);
  builder.Build(mesh.View(), &tree);
  EXPECT_EQ(Data(tree.nodes), storage);
  ASSERT_EQ(first.size(), tree.nodes.size());
  for (size_t i = 0; i < first.size(); ++i) ASSERT_EQ(first[i].bits, tree.nodes[i].bits);
}

// Nodes visited plus triangles tested per ray, the traversal cost `sheer kdtree --validate` reports.
double TraversalCostPerRay(const KdTree<CpuBackend>& tree, const TriangleView& tris, const std::vector<Ray>& rays) {
  TraversalCounters counters;
  for (const Ray& ray : rays) {
    Hit hit;
    IntersectClosest(tree.View(), tris, ray, 0, kInfinity, &hit, &counters);
  }
  return double(counters.nodes + counters.triangles) / double(rays.size());
}

// The Zhou tree against the reference SAH tree: SAH cost within 1.10x and traversal cost within
// 1.15x on the synthetic scenes and every model, for the trees the frame loop builds and for
// perfect splits (printed for the report; the default scene is checked through `sheer kdtree` in
// cmd_kdtree_test.cpp).
TEST(KdTree, ZhouSahCostIsCloseToTheReference) {
  std::vector<std::pair<std::string, Triangles>> scenes;
  for (const std::string& name : SyntheticSceneNames()) scenes.push_back({name, SyntheticScene(name)});
  for (const char* name : {"cornell-box/CornellBox-Original.obj", "cornell-box/CornellBox-Sphere.obj",
                           "cornell-box/CornellBox-Glossy.obj", "cornell-box/CornellBox-Glossy-Floor.obj",
                           "cornell-box/CornellBox-Mirror.obj", "cornell-box/CornellBox-Water.obj",
                           "cornell-box/CornellBox-Empty-CO.obj", "cornell-box/CornellBox-Empty-RG.obj",
                           "cornell-box/CornellBox-Empty-Squashed.obj", "cornell-box/CornellBox-Empty-White.obj",
                           "cornell-box/water.obj", "holodeck/holodeck.obj", "bunny/stanford-bunny.obj"}) {
    std::string path = ModelPath(name);
    if (!path.empty()) scenes.push_back({name, LoadScene(path).triangles});
  }
  for (auto& [name, t] : scenes) {
    TestMesh mesh(t);
    KdTree<CpuBackend> reference;
    BuildReferenceKdTree(mesh.View(), &reference);
    std::vector<Ray> rays = TestRays(t, 2000, 1000, 14);
    double reference_cost = TraversalCostPerRay(reference, mesh.View(), rays);
    for (bool perfect_splits : {false, true}) {
      KdTree<CpuBackend> zhou;
      ZhouBuilder<CpuBackend> builder;
      builder.perfect_splits = perfect_splits;
      builder.Build(mesh.View(), &zhou);
      double ratio = zhou.stats.sah_cost / reference.stats.sah_cost;
      double zhou_cost = TraversalCostPerRay(zhou, mesh.View(), rays);
      std::printf("[ sah      ] %-42s %-8s sah %.2f / %.2f = %.3f, per ray %.2f / %.2f = %.3f\n", name.c_str(),
                  perfect_splits ? "perfect" : "frame", zhou.stats.sah_cost, reference.stats.sah_cost, ratio, zhou_cost,
                  reference_cost, zhou_cost / reference_cost);
      EXPECT_LT(ratio, 1.10) << name << (perfect_splits ? ", perfect splits" : "");
      EXPECT_LT(zhou_cost, 1.15 * reference_cost) << name << (perfect_splits ? ", perfect splits" : "");
    }
  }
}

TEST(KdTree, RaysParallelToSplitPlanesAndOnPlanesGiveNoNaN) {
  Triangles t;
  AddGrid(&t, Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), 16, 16);
  AddGrid(&t, Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 0, 1), 16, 16);
  AddGrid(&t, Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), 16, 16);
  TestMesh mesh(t);
  Built b = BuildBoth(mesh);
  // Origins on every split plane, directions with zero components along that axis and others
  std::vector<Ray> rays;
  Rng rng(15);
  for (const KdTree<CpuBackend>* tree : {&b.zhou, &b.reference}) {
    for (const KdNode& n : tree->nodes) {
      if (n.IsLeaf()) continue;
      int a = n.Axis();
      Vec3 o(0.1f + 0.8f * rng.Uniform(), 0.1f + 0.8f * rng.Uniform(), 0.1f + 0.8f * rng.Uniform());
      o[a] = n.Split();
      Vec3 d = RandomDirection(rng);
      d[a] = 0;
      rays.push_back({o, d});
      Vec3 d2(0, 0, 0);
      d2[(a + 1) % 3] = rng.Uniform() < 0.5f ? -1.0f : 1.0f;
      rays.push_back({o, d2});
      rays.push_back({o, RandomDirection(rng)});
    }
  }
  for (const KdTree<CpuBackend>* tree : {&b.zhou, &b.reference}) {
    ValidationResult r = CompareWithBruteForce(tree->View(), mesh.View(), rays);
    EXPECT_EQ(r.mismatches, 0) << r.first;
    for (const Ray& ray : rays) {
      Hit hit;
      if (IntersectClosest(tree->View(), mesh.View(), ray, 0, kInfinity, &hit)) {
        ASSERT_TRUE(IsFinite(hit.t) && IsFinite(hit.u) && IsFinite(hit.v));
      }
    }
  }
}

TEST(KdTree, TransmittanceMultipliesEachLayerOnce) {
  Triangles t;
  // Two translucent layers (fine grids, so the ray crosses shared edges and duplicated triangles)
  AddGrid(&t, Vec3(-1, -1, 1), Vec3(2, 0, 0), Vec3(0, 2, 0), 20, 20);
  AddGrid(&t, Vec3(-1, -1, 2), Vec3(2, 0, 0), Vec3(0, 2, 0), 20, 20);
  uint32_t layer = uint32_t(t.size() / 2);
  // An opaque wall behind both
  AddGrid(&t, Vec3(-4, -4, 3), Vec3(8, 0, 0), Vec3(0, 8, 0), 4, 4);
  uint32_t wall = uint32_t(2 * layer);
  TestMesh mesh(t);
  Built b = BuildBoth(mesh);
  auto surface = [=](const Hit& h) {
    if (h.tri >= wall) return Vec3(0.0f);
    return h.tri < layer ? Vec3(0.5f, 0.25f, 1.0f) : Vec3(0.3f, 0.5f, 1.0f);
  };
  for (const KdTree<CpuBackend>* tree : {&b.zhou, &b.reference}) {
    // Through a grid vertex shared by six triangles, an edge, and a face interior
    for (Vec3 target : {Vec3(0, 0, 1), Vec3(0.05f, 0, 1), Vec3(0.123f, 0.456f, 1)}) {
      Vec3 o(0, 0, 0);
      Vec3 d = target - o;
      Vec3 tr = Transmittance(tree->View(), mesh.View(), {o, d}, 2.5f / d.z, surface);
      EXPECT_FLOAT_EQ(tr.x, 0.15f);
      EXPECT_FLOAT_EQ(tr.y, 0.125f);
      EXPECT_FLOAT_EQ(tr.z, 1.0f);
      Vec3 blocked = Transmittance(tree->View(), mesh.View(), {o, d}, 10.0f, surface);
      EXPECT_EQ(blocked, Vec3(0.0f));
    }
  }
}

TEST(KdTree, ReferenceTreeIsWellFormedAndRecordsStatistics) {
  Triangles t;
  AddGrid(&t, Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0.2f), 30, 30);
  TestMesh mesh(t);
  Built b = BuildBoth(mesh);
  for (const KdTree<CpuBackend>* tree : {&b.zhou, &b.reference}) {
    KdTreeShape shape =
        AnalyzeKdTree(Data(tree->nodes), uint32_t(tree->nodes.size()), uint32_t(tree->indices.size()), tree->bounds);
    EXPECT_EQ(shape.leaves, tree->stats.leaves);
    EXPECT_EQ(tree->stats.nodes, 2 * tree->stats.leaves - 1);
    EXPECT_GE(tree->stats.refs_per_triangle, 1.0);
    EXPECT_GT(tree->stats.depth, 3u);
    EXPECT_LE(tree->stats.depth, uint32_t(kMaxTreeDepth));
    EXPECT_LT(tree->stats.sah_cost, double(t.size()));
  }
}

TEST(KdTree, CudaBuildsTheSameTreeAsTheCpu) {
  if (!CudaBackendBuilt() || CudaDeviceCount() == 0) GTEST_SKIP() << "no CUDA backend or device";
  Triangles t;
  AddGrid(&t, Vec3(-1, 0, 0), Vec3(2, 0, 0.3f), Vec3(0, 2, 0), 60, 50);
  Rng rng(16);
  for (int i = 0; i < 2000; ++i) {
    Vec3 c = RandomIn(rng, Aabb(Vec3(-2), Vec3(2)));
    AddTriangle(&t, c, c + RandomDirection(rng) * 0.3f, c + RandomDirection(rng) * 0.3f);
  }
  TestMesh mesh(t);
  KdTree<CpuBackend> cpu, cuda;
  ZhouBuilder<CpuBackend> builder;
  builder.Build(mesh.View(), &cpu);
  std::vector<double> ms;
  BuildZhouOnCuda(t, 2, false, &cuda, &ms);
  ASSERT_EQ(cpu.nodes.size(), cuda.nodes.size());
  for (size_t i = 0; i < cpu.nodes.size(); ++i) {
    ASSERT_EQ(cpu.nodes[i].bits, cuda.nodes[i].bits) << "node " << i;
    ASSERT_EQ(cpu.nodes[i].data, cuda.nodes[i].data) << "node " << i;
  }
  EXPECT_TRUE(cpu.indices == cuda.indices);
}

}  // namespace
}  // namespace sheer::test
