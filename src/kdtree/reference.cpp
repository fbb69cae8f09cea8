// Reference kd-tree builder (host): Wald and Havran 2006, the O(N log N) full-sweep SAH with
// perfect splits. One event list per axis is sorted once at the root and kept sorted through the
// splits: the events of triangles on one side are split off in order, those of straddling
// triangles (clipped to each child) are sorted on their own and merged in.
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

// A box plane of a triangle along one axis. At equal positions ends come first, then planar
// (flat) triangles, then starts: the order the sweep counts them in.
enum EventType : uint32_t { kEnd = 0, kPlanar = 1, kStart = 2 };
struct Event {
  float pos;
  uint32_t type;
  uint32_t tri;
};
bool operator<(const Event& a, const Event& b) {
  if (a.pos != b.pos) return a.pos < b.pos;
  if (a.type != b.type) return a.type < b.type;
  return a.tri < b.tri;
}

// A node's triangles (with their boxes clipped to the node) and its three sorted event lists.
struct NodeWork {
  std::vector<Prim> prims;
  std::vector<Event> events[3];
};

void AddEvents(const Prim& p, std::vector<Event>* events) {
  for (int axis = 0; axis < 3; ++axis) {
    float lo = p.box.lo[axis], hi = p.box.hi[axis];
    if (lo == hi) {
      events[axis].push_back({lo, kPlanar, p.tri});
    } else {
      events[axis].push_back({lo, kStart, p.tri});
      events[axis].push_back({hi, kEnd, p.tri});
    }
  }
}

// A child's event list: its one-sided triangles' events (in order) merged with its straddling
// triangles' new events (sorted here).
void MergeEvents(const std::vector<Event>& kept, std::vector<Event>* fresh, std::vector<Event>* out) {
  std::sort(fresh->begin(), fresh->end());
  out->resize(kept.size() + fresh->size());
  std::merge(kept.begin(), kept.end(), fresh->begin(), fresh->end(), out->begin());
}

struct Split {
  int axis = -1;
  float pos = 0;
  float cost = 0;
};

// Sides of a split for a triangle: below (lo < s or flat at s), above (hi > s), or both.
enum Side : uint8_t { kBelow = 1, kAbove = 2, kBoth = 3 };

class ReferenceBuild {
 public:
  explicit ReferenceBuild(const TriangleView& tris) : tris_(tris), side_(tris.count) {}

  void Node(NodeWork& work, const Aabb& cell, uint32_t depth) {
    uint32_t me = uint32_t(nodes_.size());
    nodes_.push_back(KdNode::Leaf(0, 0));
    Split s = depth < uint32_t(kMaxTreeDepth) ? FindSplit(work, cell) : Split();
    if (s.axis < 0) {
      nodes_[me] = KdNode::Leaf(uint32_t(work.prims.size()), uint32_t(indices_.size()));
      for (const Prim& p : work.prims) indices_.push_back(p.tri);
      return;
    }
    // Classify; straddling triangles are clipped to each child (perfect splits) and their new
    // events sorted
    Aabb below_cell = cell, above_cell = cell;
    below_cell.hi[s.axis] = s.pos;
    above_cell.lo[s.axis] = s.pos;
    NodeWork below, above;
    std::vector<Event> below_new[3], above_new[3];
    for (const Prim& p : work.prims) {
      bool b = p.box.lo[s.axis] < s.pos || (p.box.lo[s.axis] == s.pos && p.box.hi[s.axis] == s.pos);
      bool a = p.box.hi[s.axis] > s.pos;
      side_[p.tri] = b && a ? kBoth : b ? kBelow : kAbove;
      if (b && a) {
        // Clipped once and split at the plane (the crossing points on both sides, so rounding
        // never loses a sliver at the plane)
        Aabb cb, ca;
        SplitClippedTriangle(tris_.p0[p.tri], tris_.p1[p.tri], tris_.p2[p.tri], p.box, s.axis, s.pos, &cb, &ca);
        if (!cb.Empty()) {
          below.prims.push_back({p.tri, cb});
          AddEvents(below.prims.back(), below_new);
        }
        if (!ca.Empty()) {
          above.prims.push_back({p.tri, ca});
          AddEvents(above.prims.back(), above_new);
        }
      } else if (b) {
        below.prims.push_back(p);
      } else {
        above.prims.push_back(p);
      }
    }
    // Per axis: the one-sided triangles' events keep their order; merge in the straddlers' events
    std::vector<Event> below_old, above_old;
    for (int axis = 0; axis < 3; ++axis) {
      below_old.clear();
      above_old.clear();
      for (const Event& e : work.events[axis]) {
        uint8_t side = side_[e.tri];
        if (side == kBelow)
          below_old.push_back(e);
        else if (side == kAbove)
          above_old.push_back(e);
      }
      std::vector<Event>().swap(work.events[axis]);
      MergeEvents(below_old, &below_new[axis], &below.events[axis]);
      MergeEvents(above_old, &above_new[axis], &above.events[axis]);
    }
    std::vector<Prim>().swap(work.prims);
    nodes_[me] = KdNode::Interior(s.axis, s.pos, 0);
    Node(below, below_cell, depth + 1);
    nodes_[me] = KdNode::Interior(s.axis, s.pos, uint32_t(nodes_.size()));
    Node(above, above_cell, depth + 1);
  }

  std::vector<KdNode> nodes_;
  std::vector<uint32_t> indices_;

 private:
  // Eq. (6) over every plane strictly inside the cell, one linear sweep per axis over its sorted
  // events: before s, below = lo < s; at s, ends and planar triangles leave the above count and
  // planar ones join below. None where a leaf is cheaper.
  Split FindSplit(const NodeWork& work, const Aabb& cell) const {
    Split best;
    size_t count = work.prims.size();
    float area = cell.SurfaceArea();
    if (count == 0 || !(area > 0)) return best;
    best.cost = kIntersectCost * float(count);
    Vec3 ext = cell.Extent();
    for (int axis = 0; axis < 3; ++axis) {
      int u = axis == 2 ? 0 : axis + 1, v = 3 - axis - u;
      float face = ext[u] * ext[v], perimeter = ext[u] + ext[v];
      const std::vector<Event>& events = work.events[axis];
      size_t below = 0, above = count;
      for (size_t i = 0; i < events.size();) {
        float s = events[i].pos;
        size_t ends = 0, planar = 0, starts = 0;
        for (; i < events.size() && events[i].pos == s && events[i].type == kEnd; ++i) ++ends;
        for (; i < events.size() && events[i].pos == s && events[i].type == kPlanar; ++i) ++planar;
        for (; i < events.size() && events[i].pos == s && events[i].type == kStart; ++i) ++starts;
        above -= ends + planar;
        if (s > cell.lo[axis] && s < cell.hi[axis]) {
          float nb = float(below + planar), na = float(above);
          float area_below = 2 * (face + perimeter * (s - cell.lo[axis]));
          float area_above = 2 * (face + perimeter * (cell.hi[axis] - s));
          float cost = kTraversalCost + kIntersectCost * (nb * area_below + na * area_above) / area;
          if (cost < best.cost) {
            best.cost = cost;
            best.axis = axis;
            best.pos = s;
          }
        }
        below += starts + planar;
      }
    }
    return best;
  }

  const TriangleView& tris_;
  std::vector<uint8_t> side_;
};

}  // namespace

void BuildReferenceKdTree(const TriangleView& tris, KdTree<CpuBackend>* tree) {
  auto start = std::chrono::steady_clock::now();
  ReferenceBuild build(tris);
  NodeWork root_work;
  root_work.prims.reserve(tris.count);
  for (auto& e : root_work.events) e.reserve(2 * size_t(tris.count));
  Aabb root;
  for (uint32_t i = 0; i < tris.count; ++i) {
    Aabb b = tris.Bounds(i);
    root.Grow(b);
    root_work.prims.push_back({i, b});
    AddEvents(root_work.prims.back(), root_work.events);
  }
  for (auto& e : root_work.events) std::sort(e.begin(), e.end());
  build.Node(root_work, root, 0);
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
