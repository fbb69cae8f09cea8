#include <string>

#include "base/error.h"
#include "kdtree/kdtree.h"

namespace sheer {

KdTreeShape AnalyzeKdTree(const KdNode* nodes, uint32_t node_count, uint32_t index_count, const Aabb& bounds) {
  KdTreeShape shape;
  if (node_count == 0) throw Error("kd-tree has no nodes");
  float root_area = bounds.SurfaceArea();
  double inv_root = root_area > 0 ? 1.0 / root_area : 1.0;
  struct Item {
    uint32_t node, depth;
    Aabb cell;
  };
  // A fixed stack (depth first holds at most depth + 1 entries): no allocation per build
  constexpr int kStackSize = 2 * kMaxTreeDepth + 8;
  Item stack[kStackSize];
  int sp = 0;
  stack[sp++] = {0, 0, bounds};
  // Depth first, left child first: a preorder layout visits the nodes in index order
  uint32_t expected = 0;
  while (sp > 0) {
    Item it = stack[--sp];
    if (it.node != expected)
      throw Error("kd-tree node " + std::to_string(it.node) + " is out of preorder (expected " +
                  std::to_string(expected) + ")");
    ++expected;
    KdNode n = nodes[it.node];
    double area = bounds.Empty() ? 0.0 : double(it.cell.SurfaceArea()) * inv_root;
    if (it.depth > shape.depth) shape.depth = it.depth;
    if (n.IsLeaf()) {
      if (uint64_t(n.TriangleOffset()) + n.TriangleCount() > index_count)
        throw Error("kd-tree leaf " + std::to_string(it.node) + " reads past the index list");
      shape.leaves++;
      shape.references += n.TriangleCount();
      shape.sah_cost += kIntersectCost * n.TriangleCount() * area;
      continue;
    }
    uint32_t right = n.RightChild();
    if (right <= it.node + 1 || right >= node_count)
      throw Error("kd-tree node " + std::to_string(it.node) + " has right child " + std::to_string(right) +
                  " out of range");
    shape.sah_cost += kTraversalCost * area;
    Aabb below = it.cell, above = it.cell;
    below.hi[n.Axis()] = n.Split();
    above.lo[n.Axis()] = n.Split();
    if (sp + 2 > kStackSize) throw Error("kd-tree is deeper than " + std::to_string(kStackSize - 2) + " levels");
    stack[sp++] = {right, it.depth + 1, above};
    stack[sp++] = {it.node + 1, it.depth + 1, below};
  }
  if (expected != node_count)
    throw Error("kd-tree has " + std::to_string(node_count) + " nodes but " + std::to_string(expected) +
                " are reachable");
  return shape;
}

}  // namespace sheer
