// Reference kd-tree builder (host): at every node the exact SAH over all planes of the clipped
// triangle boxes (perfect splits, Wald and Havran 2006), found by sorted sweeps per axis.
#include <algorithm>
#include <chrono>
#include <vector>

#include "kdtree/clip.h"
#include "kdtree/kdtree.h"

namespace sheer {

namespace {

struct Prim {
  uint32_t tri;
  Aabb box;
};

struct Split {
  int axis = -1;
  float pos = 0;
  float cost = 0;
};

class ReferenceBuild {
 public:
  explicit ReferenceBuild(const TriangleView& tris) : tris_(tris) {}

  void Node(std::vector<Prim>& prims, const Aabb& cell, uint32_t depth) {
    uint32_t me = uint32_t(nodes_.size());
    nodes_.push_back(KdNode::Leaf(0, 0));
    Split s = depth < uint32_t(kMaxTreeDepth) ? FindSplit(prims, cell) : Split();
    if (s.axis < 0) {
      nodes_[me] = KdNode::Leaf(uint32_t(prims.size()), uint32_t(indices_.size()));
      for (const Prim& p : prims) indices_.push_back(p.tri);
      return;
    }
    // Partition; straddling triangles are clipped to each child (perfect splits)
    Aabb below_cell = cell, above_cell = cell;
    below_cell.hi[s.axis] = s.pos;
    above_cell.lo[s.axis] = s.pos;
    std::vector<Prim> below, above;
    for (const Prim& p : prims) {
      bool b = p.box.lo[s.axis] < s.pos || (p.box.lo[s.axis] == s.pos && p.box.hi[s.axis] == s.pos);
      bool a = p.box.hi[s.axis] > s.pos;
      if (b && a) {
        Aabb pb = p.box, pa = p.box;
        pb.hi[s.axis] = s.pos;
        pa.lo[s.axis] = s.pos;
        Aabb cb = ClipTriangleToBox(tris_.p0[p.tri], tris_.p1[p.tri], tris_.p2[p.tri], pb);
        Aabb ca = ClipTriangleToBox(tris_.p0[p.tri], tris_.p1[p.tri], tris_.p2[p.tri], pa);
        if (!cb.Empty()) below.push_back({p.tri, cb});
        if (!ca.Empty()) above.push_back({p.tri, ca});
      } else if (b) {
        below.push_back(p);
      } else {
        above.push_back(p);
      }
    }
    std::vector<Prim>().swap(prims);
    nodes_[me] = KdNode::Interior(s.axis, s.pos, 0);
    Node(below, below_cell, depth + 1);
    nodes_[me] = KdNode::Interior(s.axis, s.pos, uint32_t(nodes_.size()));
    Node(above, above_cell, depth + 1);
  }

  std::vector<KdNode> nodes_;
  std::vector<uint32_t> indices_;

 private:
  // Eq. (6) over every plane strictly inside the cell; none where a leaf is cheaper
  Split FindSplit(const std::vector<Prim>& prims, const Aabb& cell) {
    Split best;
    float n = float(prims.size());
    float leaf_cost = kIntersectCost * n;
    float area = cell.SurfaceArea();
    if (prims.empty() || !(area > 0)) return best;
    best.cost = leaf_cost;
    Vec3 ext = cell.Extent();
    for (int axis = 0; axis < 3; ++axis) {
      lo_.clear();
      hi_.clear();
      planar_.clear();
      for (const Prim& p : prims) {
        lo_.push_back(p.box.lo[axis]);
        hi_.push_back(p.box.hi[axis]);
        if (p.box.lo[axis] == p.box.hi[axis]) planar_.push_back(p.box.lo[axis]);
      }
      std::sort(lo_.begin(), lo_.end());
      std::sort(hi_.begin(), hi_.end());
      std::sort(planar_.begin(), planar_.end());
      int u = axis == 2 ? 0 : axis + 1, v = 3 - axis - u;
      float face = ext[u] * ext[v], perimeter = ext[u] + ext[v];
      // Sweep the candidate planes in increasing order: below = lo < s or flat at s, above = hi > s
      size_t il = 0, ih = 0, ip = 0;
      size_t count = prims.size();
      while (il < count || ih < count) {
        float s = il < count && (ih >= count || lo_[il] <= hi_[ih]) ? lo_[il] : hi_[ih];
        size_t lo_before = il;
        while (lo_before < count && lo_[lo_before] < s) ++lo_before;
        while (ip < planar_.size() && planar_[ip] < s) ++ip;
        size_t planar_end = ip;
        while (planar_end < planar_.size() && planar_[planar_end] == s) ++planar_end;
        size_t hi_at_most = ih;
        while (hi_at_most < count && hi_[hi_at_most] <= s) ++hi_at_most;
        if (s > cell.lo[axis] && s < cell.hi[axis]) {
          float nb = float(lo_before + (planar_end - ip));
          float na = float(count - hi_at_most);
          float area_below = 2 * (face + perimeter * (s - cell.lo[axis]));
          float area_above = 2 * (face + perimeter * (cell.hi[axis] - s));
          float cost = kTraversalCost + kIntersectCost * (nb * area_below + na * area_above) / area;
          if (cost < best.cost) {
            best.cost = cost;
            best.axis = axis;
            best.pos = s;
          }
        }
        // Step past every event at s
        while (il < count && lo_[il] <= s) ++il;
        ih = hi_at_most;
      }
    }
    return best;
  }

  const TriangleView& tris_;
  std::vector<float> lo_, hi_, planar_;
};

}  // namespace

void BuildReferenceKdTree(const TriangleView& tris, KdTree<CpuBackend>* tree) {
  auto start = std::chrono::steady_clock::now();
  ReferenceBuild build(tris);
  std::vector<Prim> prims;
  prims.reserve(tris.count);
  Aabb root;
  for (uint32_t i = 0; i < tris.count; ++i) {
    Aabb b = tris.Bounds(i);
    root.Grow(b);
    prims.push_back({i, b});
  }
  build.Node(prims, root, 0);
  CopyIn(build.nodes_, &tree->nodes);
  CopyIn(build.indices_, &tree->indices);
  tree->bounds = root;
  auto end = std::chrono::steady_clock::now();
  KdTreeShape shape =
      AnalyzeKdTree(build.nodes_.data(), uint32_t(build.nodes_.size()), uint32_t(build.indices_.size()), root);
  KdBuildStats& s = tree->stats;
  s = KdBuildStats();
  s.total_ms = std::chrono::duration<double, std::milli>(end - start).count();
  s.triangles = tris.count;
  s.nodes = uint32_t(build.nodes_.size());
  s.leaves = shape.leaves;
  s.depth = shape.depth;
  s.references = shape.references;
  s.refs_per_triangle = tris.count ? double(shape.references) / tris.count : 0;
  s.sah_cost = shape.sah_cost;
}

}  // namespace sheer
