// The closest-hit walk of a tree whose split planes pass within the interval slack of a ray's
// exit from a cell: the case behind the reference tree's mismatches against brute force on the
// default scene (two curtain triangles that share a vertex, a ray aimed exactly at it).
#include <gtest/gtest.h>

#include <vector>

#include "kdtree/kdtree.h"
#include "kdtree/traverse.h"
#include "kdtree_test_util.h"

namespace sheer::test {
namespace {

// Two curtain triangles of the default scene after 1 s, sharing vertex V, and the validation ray
// aimed at V. Brute force hits `a` at t = 0.999999881 and `b` at 0.99999994: a tie at V that
// rounding breaks towards `a`.
const Vec3 kV(-0x1.63b92ep-1f, 0x1.8d9a94p-1f, 0x1.5aec5p-6f);
const Vec3 kA0(-0x1.63c148p-1f, 0x1.9efe98p-1f, 0x1.22cb96p-6f), kA1(-0x1.6ef0e8p-1f, 0x1.8d6948p-1f, 0x1.1e327p-6f);
const Vec3 kB0(-0x1.58663p-1f, 0x1.9f1432p-1f, 0x1.3b337ap-6f), kB2(-0x1.5864fap-1f, 0x1.8db894p-1f, 0x1.7df7d6p-6f);
const Ray kRay{Vec3(-0x1.e8318p-2f, 0x1.312f7p-1f, 0x1.ce39e8p+1f),
               Vec3(-0x1.be81b8p-3f, 0x1.71ac9p-3f, -0x1.cb841p+1f)};
// A plane z = kZ the ray crosses at t = 1.00001001: past the far end (t = 1) of the cell x > V.x,
// but within the slack, so the walk visits the cell beyond it too.
const float kZ = 0x1.5a54cap-6f;

TEST(KdTreeTraversal, SplitCrossedJustPastACellDoesNotEndTheWalkBeforeANearerTie) {
  Triangles t;
  t.push_back(kA0, kA1, kV, Vec3(0, 0, 1), Vec3(0, 0, 1), Vec3(0, 0, 1), 0);
  t.push_back(kB0, kV, kB2, Vec3(0, 0, 1), Vec3(0, 0, 1), Vec3(0, 0, 1), 0);
  TestMesh mesh(t);
  Aabb bounds = mesh.View().Bounds(0);
  bounds.Grow(mesh.View().Bounds(1));
  // a lies in x <= V.x, b in x >= V.x on both sides of z = kZ: the tree the reference builder
  // made around V, reduced to these two triangles
  std::vector<KdNode> nodes = {KdNode::Interior(0, kV.x, 2), KdNode::Leaf(1, 0), KdNode::Interior(2, kZ, 4),
                               KdNode::Leaf(1, 1), KdNode::Leaf(1, 2)};
  std::vector<uint32_t> indices = {0, 1, 1};
  KdTreeView tree{nodes.data(), indices.data(), bounds, uint32_t(nodes.size()), uint32_t(indices.size())};

  Hit brute, walked;
  ASSERT_TRUE(IntersectBruteForce(mesh.View(), kRay, 0, kInfinity, &brute));
  ASSERT_EQ(brute.tri, 0u);
  ASSERT_TRUE(IntersectClosest(tree, mesh.View(), kRay, 0, kInfinity, &walked));
  EXPECT_EQ(walked.tri, brute.tri) << "walked t " << walked.t << ", brute force t " << brute.t;
  EXPECT_EQ(walked.t, brute.t);
}

}  // namespace
}  // namespace sheer::test
