// Node boxes of a kd-tree for the kd-tree view: every node's box, computed on the host by walking
// the preorder nodes down from the root bounds, and the nodes a picked ray visits.
#pragma once

#include <cstdint>
#include <cstring>
#include <vector>

#include "base/math.h"
#include "scene/scene.h"

namespace sheer {

struct KdNodeBox {
  Aabb box;
  uint32_t node = 0;
  int depth = 0;  // the root is at depth 0
  bool leaf = false;
  uint32_t triangles = 0;  // leaves: how many triangle references they hold
};

// Which node boxes the kd-tree view draws.
struct KdViewFilter {
  bool leaves_only = false;
  int max_depth = -1;  // -1: every depth
  bool Shows(const KdNodeBox& b) const {
    if (max_depth >= 0 && b.depth > max_depth) return false;
    return !leaves_only || b.leaf || b.depth == max_depth;
  }
};

// Walks the preorder nodes of kdtree/kdtree.h (bits & 3: split axis, 3 = leaf; bits >> 2: right
// child index or leaf triangle count; data: split position as float bits; the left child is the
// next node) from the root box, appending every node's box to `out` in preorder.
// Malformed child indices stop that branch instead of reading out of range.
template <class Node>
void KdNodeBoxes(const Node* nodes, uint32_t node_count, const Aabb& bounds, std::vector<KdNodeBox>* out) {
  out->clear();
  if (node_count == 0) return;
  struct Item {
    uint32_t node;
    int depth;
    Aabb box;
  };
  std::vector<Item> stack = {{0, 0, bounds}};
  while (!stack.empty()) {
    Item item = stack.back();
    stack.pop_back();
    const Node& n = nodes[item.node];
    uint32_t axis = n.bits & 3u;
    KdNodeBox b;
    b.box = item.box;
    b.node = item.node;
    b.depth = item.depth;
    b.leaf = axis == 3u;
    b.triangles = b.leaf ? n.bits >> 2 : 0;
    out->push_back(b);
    if (b.leaf) continue;
    // Split the box at the plane; push the right child first so the left comes out first.
    float split;
    std::memcpy(&split, &n.data, sizeof(float));
    uint32_t right = n.bits >> 2;
    Aabb left_box = item.box, right_box = item.box;
    left_box.hi[int(axis)] = split;
    right_box.lo[int(axis)] = split;
    if (right > item.node + 1 && right < node_count) stack.push_back({right, item.depth + 1, right_box});
    if (item.node + 1 < node_count && item.node + 1 < right) stack.push_back({item.node + 1, item.depth + 1, left_box});
  }
}

// Ray-box overlap of the segment [tmin, tmax] (slab test; rays parallel to a slab work).
bool SegmentOverlapsBox(const Ray& ray, float tmin, float tmax, const Aabb& box);

// Indices into `boxes` of the nodes a front-to-back traversal of the ray visits before it stops
// at a hit at distance t_hit (kInfinity: no hit): every node whose box the segment crosses.
std::vector<uint32_t> NodesVisited(const std::vector<KdNodeBox>& boxes, const Ray& ray, float t_hit);

// Distance to the closest triangle the ray hits (kInfinity: none), by testing every triangle;
// for the one ray a click picks, independent of the tree it checks.
float ClosestHitDistance(const Triangles& triangles, const Ray& ray);

}  // namespace sheer
