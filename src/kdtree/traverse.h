// Ray queries on the kd-tree: closest hit and shadow-ray transmittance (DESIGN.md section 3).
// Stack-based front-to-back traversal with the watertight ray-triangle test of Woop, Benthin
// and Wald 2013; compiled by both backends.
#pragma once

#include "kdtree/kdtree.h"
#include "kdtree/watertight4.h"

namespace sheer {

struct TraversalCounters {
  uint32_t nodes = 0;      // nodes visited
  uint32_t triangles = 0;  // ray-triangle tests
};

// Parametric interval of a ray inside a box; false where it misses. Zero direction components
// are handled by the origin's position, never by 0 * inf; a quotient, not a product with the
// inverse, so a component too small to invert with the origin on a face gives 0, not NaN.
SHEER_CPU_GPU inline bool RayBoxInterval(const Ray& ray, const Aabb& box, float* t0, float* t1) {
  float tn = *t0, tf = *t1;
  for (int a = 0; a < 3; ++a) {
    float o = ray.o[a], d = ray.d[a];
    if (d == 0) {
      if (o < box.lo[a] || o > box.hi[a]) return false;
      continue;
    }
    float ta = (box.lo[a] - o) / d, tb = (box.hi[a] - o) / d;
    if (ta > tb) {
      float s = ta;
      ta = tb;
      tb = s;
    }
    // Widen by a few ulps so hits on the box faces are kept
    ta *= 1 - 3e-7f * 3;
    tb *= 1 + 3e-7f * 3;
    tn = ta > tn ? ta : tn;
    tf = tb < tf ? tb : tf;
    if (tn > tf) return false;
  }
  *t0 = tn;
  *t1 = tf;
  return true;
}

// Relative slack of the interval tests: a split crossing within a few ulps of an interval's end
// visits both children, so hits on split planes are never culled.
constexpr float kIntervalSlack = 1e-5f;
constexpr int kTraversalStackSize = kMaxTreeDepth + 4;

// Front-to-back walk over the leaves the ray crosses within [t0, t1]. leaf(node, t0, t1) tests a
// leaf over its interval and returns the distance past which nothing more is wanted (the closest
// hit so far, or a negative value to stop); nodes that start beyond it are skipped.
template <class F>
SHEER_CPU_GPU SHEER_INLINE void TraverseLeaves(const KdTreeView& tree, const Ray& ray, float t0, float t1, F leaf,
                                               TraversalCounters* counters = nullptr) {
  if (tree.node_count == 0 || tree.bounds.Empty() || !RayBoxInterval(ray, tree.bounds, &t0, &t1)) return;
  struct Entry {
    uint32_t node;
    float t0, t1;
  };
  Entry stack[kTraversalStackSize];
  int sp = 0;
  uint32_t node = 0;
  // The ray by axis, so a node's split axis picks its components by index; the inverse direction
  // turns the division of every step into a product (infinite for a component too small to invert)
  const float origin[3] = {ray.o.x, ray.o.y, ray.o.z};
  const float dir[3] = {ray.d.x, ray.d.y, ray.d.z};
  const float inv_dir[3] = {1.0f / ray.d.x, 1.0f / ray.d.y, 1.0f / ray.d.z};
  for (;;) {
    KdNode n = tree.nodes[node];
    if (counters) counters->nodes++;
    if (!n.IsLeaf()) {
      // Order the children front to back
      int a = n.Axis();
      float split = n.Split();
      float o = origin[a], d = dir[a];
      uint32_t left = node + 1, right = n.RightChild();
      if (d == 0) {
        if (o < split) {
          node = left;
        } else if (o > split) {
          node = right;
        } else {
          stack[sp++] = {right, t0, t1};
          node = left;
        }
        continue;
      }
      // NaN (0 * inf, an origin on the plane with a direction too small to invert) means 0
      float t_split = (split - o) * inv_dir[a];
      bool below_first = o < split || (o == split && d < 0);
      uint32_t near_child = below_first ? left : right, far_child = below_first ? right : left;
      if (!(t_split > 0) || t_split > t1 * (1 + kIntervalSlack)) {
        node = near_child;
      } else if (t_split < t0 * (1 - kIntervalSlack)) {
        node = far_child;
      } else {
        stack[sp++] = {far_child, t_split < t0 ? t0 : t_split, t1};
        node = near_child;
        t1 = t_split > t1 ? t1 : t_split;
      }
      continue;
    }
    float cutoff = leaf(n, t0, t1);
    // Next node front to back; stop once it starts beyond the cutoff
    if (sp == 0) return;
    Entry e = stack[--sp];
    if (!(e.t0 <= cutoff * (1 + kIntervalSlack))) return;
    node = e.node;
    t0 = e.t0;
    t1 = e.t1;
  }
}

// The triangles of the leaves, by position in the tree's index list: read through the index
// list (tools and tests), or gathered into leaf order once per tree (the tracer), which saves
// the indirection and three scattered vertex loads per test.
struct IndexedLeafTriangles {
  const uint32_t* indices;
  TriangleView tris;
  SHEER_CPU_GPU LeafTriangle operator[](uint32_t ref) const {
    uint32_t tri = indices[ref];
    return MakeLeafTriangle(tris.p0[tri], tris.p1[tri], tris.p2[tri], tri);
  }
};

struct GatheredLeafTriangles {
  const LeafTriangle* refs;
  SHEER_CPU_GPU const LeafTriangle& operator[](uint32_t ref) const { return refs[ref]; }
};

// The triangles a ray tested lately (a direct-mapped mailbox, Amanatides and Woo 1987): a triangle
// lies in many leaves (about 8 references per triangle in the default scene), and neighbouring
// leaves the ray crosses share most of theirs. Seen() records the triangle and says whether it
// was there already.
constexpr uint32_t kMailboxSize = 16;

struct Mailbox {
  uint32_t tri[kMailboxSize];
  SHEER_CPU_GPU Mailbox() {
    for (uint32_t i = 0; i < kMailboxSize; ++i) tri[i] = kNoTriangle;
  }
  SHEER_CPU_GPU bool Has(uint32_t t) const { return tri[t % kMailboxSize] == t; }
  SHEER_CPU_GPU void Add(uint32_t t) { tri[t % kMailboxSize] = t; }
  SHEER_CPU_GPU bool Seen(uint32_t t) {
    if (Has(t)) return true;
    Add(t);
    return false;
  }
};

// Closest hit with t in (tmin, tmax); false where the ray hits nothing. A triangle tested once
// is not tested again in a later leaf: its answer cannot change (the test ignores leaf bounds).
template <class L>
SHEER_CPU_GPU bool IntersectClosest(const KdTreeView& tree, const L& leaf_tris, const Ray& ray, float tmin, float tmax,
                                    Hit* hit, TraversalCounters* counters = nullptr) {
  hit->t = tmax;
  hit->tri = kNoTriangle;
  WatertightRay wray = MakeWatertightRay(ray);
  Mailbox tested;
  TraverseLeaves(
      tree, ray, tmin > 0 ? tmin : 0, tmax,
      [&](KdNode n, float, float) {
        // Test the leaf's triangles not tested before, kLeafBatch at a time, in leaf order
        uint32_t first = n.TriangleOffset(), last = first + n.TriangleCount();
        for (uint32_t k = first; k < last;) {
          uint32_t batch[kLeafBatch], ids[kLeafBatch];
          int size = 0;
          for (; k < last && size < kLeafBatch; ++k) {
            uint32_t tri = leaf_tris[k].tri;
            if (tested.Seen(tri)) continue;
            batch[size] = k;
            ids[size++] = tri;
          }
          BatchCrossings<kLeafBatch> c;
          uint32_t crosses = size > 0 ? LineCrossesTriangles(wray, leaf_tris, batch, size, &c) : 0u;
          for (int i = 0; i < size; ++i) {
            if (!(crosses >> i & 1) || !(c.t[i] > tmin) || !(c.t[i] < hit->t)) continue;
            hit->t = c.t[i];
            hit->u = c.b1[i];
            hit->v = c.b2[i];
            hit->tri = ids[i];
          }
        }
        if (counters) counters->triangles += last - first;
        return hit->t;
      },
      counters);
  if (hit->tri == kNoTriangle) {
    hit->t = kInfinity;
    return false;
  }
  return true;
}

SHEER_CPU_GPU inline bool IntersectClosest(const KdTreeView& tree, const TriangleView& tris, const Ray& ray, float tmin,
                                           float tmax, Hit* hit, TraversalCounters* counters = nullptr) {
  return IntersectClosest(tree, IndexedLeafTriangles{tree.indices, tris}, ray, tmin, tmax, hit, counters);
}

// The same closest-hit query by testing every triangle (the reference for validation).
SHEER_CPU_GPU inline bool IntersectBruteForce(const TriangleView& tris, const Ray& ray, float tmin, float tmax,
                                              Hit* hit) {
  hit->t = tmax;
  hit->tri = kNoTriangle;
  for (uint32_t i = 0; i < tris.count; ++i)
    if (IntersectTriangle(ray, tris.p0[i], tris.p1[i], tris.p2[i], tmin, hit)) hit->tri = i;
  if (hit->tri == kNoTriangle) {
    hit->t = kInfinity;
    return false;
  }
  return true;
}

// Product of surface_transmittance(hit) over every surface the ray crosses in (0, tmax), each
// surface once, in one front-to-back walk: each leaf's hits are taken in increasing t up to the
// leaf's far end, and only beyond the last one taken (equal t: the first in the leaf), so a triangle duplicated in
// several leaves, or an edge shared by two triangles, counts once. Vec3(0) at the first opaque surface.
constexpr int kMaxTransmittanceSurfaces = 256;
constexpr int kLeafCrossings = 4;

template <class L, class F>
SHEER_CPU_GPU Vec3 Transmittance(const KdTreeView& tree, const L& leaf_tris, const Ray& ray, float tmax,
                                 F surface_transmittance) {
  Vec3 tr(1.0f);
  float last_t = 0;
  int surfaces = 0;
  WatertightRay wray = MakeWatertightRay(ray);
  Mailbox missed;  // triangles no later leaf can count: the line misses them, or they lie behind last_t
  TraverseLeaves(tree, ray, 0.0f, tmax, [&](KdNode n, float, float t1) {
    uint32_t first = n.TriangleOffset(), last = first + n.TriangleCount();
    float leaf_end = t1 * (1 + kIntervalSlack);
    leaf_end = leaf_end < tmax ? leaf_end : tmax;
    // The leaf's crossings, sorted by t in one pass where at most kLeafCrossings are found; the
    // triangles tested kLeafBatch at a time, in leaf order
    Hit crossing[kLeafCrossings];
    int crossings = 0;
    bool overflow = false;
    for (uint32_t k = first; k < last && !overflow;) {
      uint32_t batch[kLeafBatch], ids[kLeafBatch];
      int size = 0;
      for (; k < last && size < kLeafBatch; ++k) {
        uint32_t tri = leaf_tris[k].tri;
        if (missed.Has(tri)) continue;
        batch[size] = k;
        ids[size++] = tri;
      }
      BatchCrossings<kLeafBatch> c;
      uint32_t crosses = size > 0 ? LineCrossesTriangles(wray, leaf_tris, batch, size, &c) : 0u;
      for (int i = 0; i < size; ++i) {
        if (!(crosses >> i & 1) || !(c.t[i] > last_t)) {
          missed.Add(ids[i]);
          continue;
        }
        if (!(c.t[i] < leaf_end)) continue;
        if (crossings == kLeafCrossings) {
          overflow = true;
          break;
        }
        Hit hit;
        hit.t = c.t[i];
        hit.u = c.b1[i];
        hit.v = c.b2[i];
        hit.tri = ids[i];
        int j = crossings++;
        for (; j > 0 && crossing[j - 1].t > hit.t; --j) crossing[j] = crossing[j - 1];
        crossing[j] = hit;
      }
    }
    if (!overflow) {
      for (int j = 0; j < crossings; ++j) {
        if (!(crossing[j].t > last_t)) continue;
        tr *= surface_transmittance(crossing[j]);
        last_t = crossing[j].t;
        if ((tr.x == 0 && tr.y == 0 && tr.z == 0) || ++surfaces == kMaxTransmittanceSurfaces) return -1.0f;
      }
      return tmax;
    }
    // Many crossings in one leaf: take them nearest first, one pass each
    for (;;) {
      Hit hit;
      hit.t = leaf_end;
      for (uint32_t k = first; k < last; ++k) {
        const auto& tri = leaf_tris[k];
        if (IntersectTriangle(wray, tri, last_t, &hit)) hit.tri = tri.tri;
      }
      if (hit.tri == kNoTriangle) return tmax;
      tr *= surface_transmittance(hit);
      last_t = hit.t;
      if ((tr.x == 0 && tr.y == 0 && tr.z == 0) || ++surfaces == kMaxTransmittanceSurfaces) return -1.0f;
    }
  });
  return tr.x == 0 && tr.y == 0 && tr.z == 0 ? Vec3(0.0f) : tr;
}

template <class F>
SHEER_CPU_GPU Vec3 Transmittance(const KdTreeView& tree, const TriangleView& tris, const Ray& ray, float tmax,
                                 F surface_transmittance) {
  return Transmittance(tree, IndexedLeafTriangles{tree.indices, tris}, ray, tmax, surface_transmittance);
}

// Gathers the triangles of every leaf into leaf order (out holds index_count entries).
template <class B>
void GatherLeafTriangles(const KdTreeView& tree, const TriangleView& tris, uint32_t index_count, LeafTriangle* out) {
  IndexedLeafTriangles indexed{tree.indices, tris};
  ParallelFor<B>("kdtree.gather_leaf_triangles", index_count,
                 [=] SHEER_CPU_GPU(int64_t i) { out[i] = indexed[uint32_t(i)]; });
}

}  // namespace sheer
