#include <gtest/gtest.h>

#include <cstring>

#include "viewer/kdtree_boxes.h"
#include "viewer/kdtree_view.h"

namespace sheer {
namespace {

// The node layout of kdtree/kdtree.h.
struct Node {
  uint32_t bits, data;
};
Node Interior(int axis, float split, uint32_t right) {
  Node n;
  n.bits = uint32_t(axis) | (right << 2);
  std::memcpy(&n.data, &split, sizeof(split));
  return n;
}
Node Leaf(uint32_t count) { return {3u | (count << 2), 0}; }

// Root splits x at 1; its left child splits y at 0.5; three leaves.
std::vector<Node> SmallTree() { return {Interior(0, 1.0f, 4), Interior(1, 0.5f, 3), Leaf(2), Leaf(1), Leaf(5)}; }
const Aabb kBounds(Vec3(0, 0, 0), Vec3(2, 1, 1));

TEST(KdTreeBoxes, ChildBoxesSplitTheParentAtThePlane) {
  std::vector<Node> nodes = SmallTree();
  std::vector<KdNodeBox> boxes;
  KdNodeBoxes(nodes.data(), uint32_t(nodes.size()), kBounds, &boxes);
  ASSERT_EQ(boxes.size(), 5u);
  for (uint32_t i = 0; i < 5; ++i) EXPECT_EQ(boxes[i].node, i);  // preorder
  EXPECT_EQ(boxes[0].box.hi, Vec3(2, 1, 1));
  EXPECT_EQ(boxes[1].box.hi, Vec3(1, 1, 1));
  EXPECT_EQ(boxes[2].box.hi, Vec3(1, 0.5f, 1));
  EXPECT_EQ(boxes[3].box.lo, Vec3(0, 0.5f, 0));
  EXPECT_EQ(boxes[4].box.lo, Vec3(1, 0, 0));
  EXPECT_EQ(boxes[2].depth, 2);
  EXPECT_TRUE(boxes[4].leaf);
  EXPECT_EQ(boxes[4].triangles, 5u);
  // Leaves tile the root: their volumes add up to its volume.
  float volume = 0;
  for (const KdNodeBox& b : boxes)
    if (b.leaf) volume += b.box.Extent().x * b.box.Extent().y * b.box.Extent().z;
  EXPECT_FLOAT_EQ(volume, 2.0f);
}

TEST(KdTreeBoxes, MalformedChildIndicesDoNotReadOutOfRange) {
  std::vector<Node> nodes = {Interior(0, 1.0f, 99), Interior(2, 0.5f, 0)};
  std::vector<KdNodeBox> boxes;
  KdNodeBoxes(nodes.data(), uint32_t(nodes.size()), kBounds, &boxes);
  EXPECT_EQ(boxes.size(), 2u);
}

TEST(KdTreeBoxes, FilterShowsLeavesOnlyAndCutsAtTheDepthLimit) {
  std::vector<Node> nodes = SmallTree();
  std::vector<KdNodeBox> boxes;
  KdNodeBoxes(nodes.data(), uint32_t(nodes.size()), kBounds, &boxes);
  auto count = [&](KdViewFilter f) {
    int n = 0;
    for (const KdNodeBox& b : boxes) n += f.Shows(b);
    return n;
  };
  EXPECT_EQ(count({false, -1}), 5);
  EXPECT_EQ(count({true, -1}), 3);
  EXPECT_EQ(count({false, 1}), 3);
  EXPECT_EQ(count({true, 1}), 2);  // the depth-1 nodes are the leaves of the cut tree
  EXPECT_EQ(count({false, 0}), 1);
}

TEST(KdTreeBoxes, PickedRayVisitsOnlyTheNodesItCrossesBeforeItsHit) {
  std::vector<Node> nodes = SmallTree();
  std::vector<KdNodeBox> boxes;
  KdNodeBoxes(nodes.data(), uint32_t(nodes.size()), kBounds, &boxes);
  // Along +x at y = 0.25: the root, the left child, its lower leaf, then the right leaf.
  Ray ray = {Vec3(-1, 0.25f, 0.5f), Vec3(1, 0, 0)};
  EXPECT_EQ(NodesVisited(boxes, ray, kInfinity), (std::vector<uint32_t>{0, 1, 2, 4}));
  // A hit at x = 0.5 stops it before the right leaf.
  EXPECT_EQ(NodesVisited(boxes, ray, 1.5f), (std::vector<uint32_t>{0, 1, 2}));
  // Parallel to the y split plane, above the box: nothing.
  EXPECT_TRUE(NodesVisited(boxes, {Vec3(-1, 2, 0.5f), Vec3(1, 0, 0)}, kInfinity).empty());
}

TEST(KdTreeBoxes, ClosestHitDistanceFindsTheNearerOfTwoTriangles) {
  Triangles t;
  Vec3 n(0, 0, 1);
  t.push_back(Vec3(-1, -1, -5), Vec3(1, -1, -5), Vec3(0, 1, -5), n, n, n, 0);
  t.push_back(Vec3(-1, -1, -2), Vec3(1, -1, -2), Vec3(0, 1, -2), n, n, n, 0);
  EXPECT_NEAR(ClosestHitDistance(t, {Vec3(0, 0, 0), Vec3(0, 0, -1)}), 2.0f, 1e-5f);
  EXPECT_EQ(ClosestHitDistance(t, {Vec3(0, 0, 0), Vec3(0, 0, 1)}), kInfinity);
}

TEST(KdTreeView, GeometryHasEveryTriangleTwelveEdgesPerShownBoxAndAMarkerPerLight) {
  std::vector<Node> nodes = SmallTree();
  std::vector<KdNodeBox> boxes;
  KdNodeBoxes(nodes.data(), uint32_t(nodes.size()), kBounds, &boxes);
  Triangles t;
  Vec3 n(0, 0, 1);
  t.push_back(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), n, n, n, 1);
  Material red;
  red.color = Vec3(1, 0, 0);
  std::vector<Material> materials = {Material(), red};
  std::vector<PointLight> lights(2);
  KdViewGeometry g;
  BuildKdViewGeometry(t, materials, boxes, {true, -1}, PickedRay(), lights, kBounds, &g);
  ASSERT_EQ(g.triangles.size(), 3u);
  EXPECT_EQ(g.triangles[0].color.r, 255);
  EXPECT_EQ(g.triangles[0].color.g, 0);
  int green = 0, grey = 0;
  for (const ColorVertex& v : g.lines) {
    green += v.color.g == kNodeBoxColor.g && v.color.r == kNodeBoxColor.r;
    grey += v.color.r == kAxesColor.r && v.color.g == kAxesColor.g;
  }
  EXPECT_EQ(green, 3 * 24);  // three leaves, 12 edges of 2 vertices each
  EXPECT_EQ(grey, 6);        // three axes
  EXPECT_EQ(g.markers.size(), 2u * 24u);

  PickedRay pick;
  pick.valid = true;
  pick.ray = {Vec3(-1, 0.25f, 0.5f), Vec3(1, 0, 0)};
  BuildKdViewGeometry(t, materials, boxes, {true, -1}, pick, lights, kBounds, &g);
  int orange = 0;
  for (const ColorVertex& v : g.highlight) orange += v.color.r == kVisitedColor.r && v.color.g == kVisitedColor.g;
  EXPECT_EQ(orange, 2 * 24);                     // the two leaves the ray crosses
  EXPECT_EQ(g.highlight.size(), 2u * 24u + 2u);  // and the ray
}

}  // namespace
}  // namespace sheer
