// Ray queries on the kd-tree: closest hit and shadow-ray transmittance (DESIGN.md section 3).
// Stack-based front-to-back traversal with the watertight ray-triangle test of Woop, Benthin
// and Wald 2013; compiled by both backends.
#pragma once

#include "kdtree/kdtree.h"

namespace sheer {

constexpr uint32_t kNoTriangle = 0xffffffffu;

struct Hit {
  float t = kInfinity;
  float u = 0, v = 0;  // barycentric weights of p1 and p2
  uint32_t tri = kNoTriangle;
};

struct TraversalCounters {
  uint32_t nodes = 0;      // nodes visited
  uint32_t triangles = 0;  // ray-triangle tests
};

// A ray prepared for the watertight test (Woop, Benthin, Wald 2013): the axis permutation and
// shear that make its direction +z, and its origin in the permuted axes, computed once per ray
// rather than once per triangle.
struct WatertightRay {
  int kx = 0, ky = 1, kz = 2;
  float ox = 0, oy = 0, oz = 0;
  float sx = 0, sy = 0, sz = 0;
  bool valid = false;  // false for a zero direction, which hits nothing
};

SHEER_CPU_GPU inline WatertightRay MakeWatertightRay(const Ray& ray) {
  WatertightRay w;
  // Permute so the ray's largest direction component is z
  Vec3 ad = Abs(ray.d);
  w.kz = MaxAxis(ad);
  if (ad[w.kz] == 0) return w;
  w.kx = w.kz + 1 == 3 ? 0 : w.kz + 1;
  w.ky = w.kx + 1 == 3 ? 0 : w.kx + 1;
  if (ray.d[w.kz] < 0) {
    int k = w.kx;
    w.kx = w.ky;
    w.ky = k;
  }
  w.ox = ray.o[w.kx];
  w.oy = ray.o[w.ky];
  w.oz = ray.o[w.kz];
  w.sx = ray.d[w.kx] / ray.d[w.kz];
  w.sy = ray.d[w.ky] / ray.d[w.kz];
  w.sz = 1.0f / ray.d[w.kz];
  w.valid = true;
  return w;
}

// A triangle as the leaves hold it for traversal: its three vertices one after another, so a
// ray's axis permutation picks their components by index, and the triangle's index.
struct LeafTriangle {
  float v[9];
  uint32_t tri;
};

SHEER_CPU_GPU inline LeafTriangle MakeLeafTriangle(Vec3 p0, Vec3 p1, Vec3 p2, uint32_t tri) {
  return LeafTriangle{{p0.x, p0.y, p0.z, p1.x, p1.y, p1.z, p2.x, p2.y, p2.z}, tri};
}

// The edge functions again in double, for the rare ray that passes exactly through an edge.
SHEER_CPU_GPU inline void EdgeFunctionsInDouble(float ax, float ay, float bx, float by, float cx, float cy, float* u,
                                                float* v, float* w) {
  *u = float(double(cx) * double(by) - double(cy) * double(bx));
  *v = float(double(ax) * double(cy) - double(ay) * double(cx));
  *w = float(double(bx) * double(ay) - double(by) * double(ax));
}

// Watertight ray-triangle test of a prepared ray's line: false where the line misses the
// triangle; otherwise its distance t (of either sign) and the barycentric weights of p1 and p2.
SHEER_CPU_GPU SHEER_INLINE bool LineCrossesTriangle(const WatertightRay& ray, const LeafTriangle& tri, float* t,
                                                    float* b1, float* b2) {
  if (!ray.valid) return false;
  const float* a = tri.v;
  const float* b = tri.v + 3;
  const float* c = tri.v + 6;
  int kx = ray.kx, ky = ray.ky, kz = ray.kz;
  float sx = ray.sx, sy = ray.sy, sz = ray.sz;
  // Vertices relative to the origin, permuted and sheared into ray space
  float az = a[kz] - ray.oz, bz = b[kz] - ray.oz, cz = c[kz] - ray.oz;
  float ax = (a[kx] - ray.ox) - sx * az, ay = (a[ky] - ray.oy) - sy * az;
  float bx = (b[kx] - ray.ox) - sx * bz, by = (b[ky] - ray.oy) - sy * bz;
  float cx = (c[kx] - ray.ox) - sx * cz, cy = (c[ky] - ray.oy) - sy * cz;
  // Scaled barycentric coordinates. Rounding never flips the sign of a non-zero one, so mixed
  // signs miss at once; again in double where an edge passes exactly through the ray.
  float u = cx * by - cy * bx;
  float v = ax * cy - ay * cx;
  float w = bx * ay - by * ax;
  if ((u < 0 || v < 0 || w < 0) && (u > 0 || v > 0 || w > 0)) return false;
  if (u == 0 || v == 0 || w == 0) {
    EdgeFunctionsInDouble(ax, ay, bx, by, cx, cy, &u, &v, &w);
    if ((u < 0 || v < 0 || w < 0) && (u > 0 || v > 0 || w > 0)) return false;
  }
  float det = u + v + w;
  if (det == 0) return false;
  float t_scaled = u * (sz * az) + v * (sz * bz) + w * (sz * cz);
  float inv_det = 1.0f / det;
  *t = t_scaled * inv_det;
  *b1 = v * inv_det;
  *b2 = w * inv_det;
  return true;
}

// Watertight ray-triangle test of a prepared ray. Records a hit with t in (tmin, hit->t).
SHEER_CPU_GPU SHEER_INLINE bool IntersectTriangle(const WatertightRay& ray, const LeafTriangle& tri, float tmin,
                                                  Hit* hit) {
  float t, b1, b2;
  if (!LineCrossesTriangle(ray, tri, &t, &b1, &b2) || !(t > tmin) || !(t < hit->t)) return false;
  hit->t = t;
  hit->u = b1;
  hit->v = b2;
  return true;
}

SHEER_CPU_GPU inline bool IntersectTriangle(const WatertightRay& ray, Vec3 p0, Vec3 p1, Vec3 p2, float tmin, Hit* hit) {
  return IntersectTriangle(ray, MakeLeafTriangle(p0, p1, p2, 0), tmin, hit);
}

// Watertight ray-triangle test. Records a hit with t in (tmin, hit->t).
SHEER_CPU_GPU inline bool IntersectTriangle(const Ray& ray, Vec3 p0, Vec3 p1, Vec3 p2, float tmin, Hit* hit) {
  return IntersectTriangle(MakeWatertightRay(ray), p0, p1, p2, tmin, hit);
}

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
  // The ray by axis, so a node's split axis picks its components by index
  const float origin[3] = {ray.o.x, ray.o.y, ray.o.z};
  const float dir[3] = {ray.d.x, ray.d.y, ray.d.z};
  for (;;) {
    KdNode n = tree.nodes[node];
    if (counters) counters->nodes++;
    if (!n.IsLeaf()) {
      // Order the children front to back
      int a = n.Axis();
      float split = n.Split();
      float o = origin[a], d = dir[a];
      uint32_t left = node + 1, right = n.RightChild();
      // A direction parallel to the plane (d == 0) crosses it at +-inf, which the first test
      // sends to the origin's side (but for an infinite t1), or at NaN for an origin on the
      // plane, which fails every test: the d == 0 case is left for after them
      float t_split = (split - o) / d;
      bool below_first = o < split || (o == split && d < 0);
      uint32_t near_child = below_first ? left : right, far_child = below_first ? right : left;
      if (t_split <= 0 || t_split > t1 * (1 + kIntervalSlack)) {
        node = near_child;
      } else if (t_split < t0 * (1 - kIntervalSlack)) {
        node = far_child;
      } else if (d == 0) {
        // Parallel to the plane: the origin's side, or both sides for an origin on it
        if (o == split) {
          stack[sp++] = {right, t0, t1};
          node = left;
        } else {
          node = o < split ? left : right;
        }
      } else {
        // The far child starts at the crossing, kept within [t0, t1] so that entries deeper in
        // the stack never start nearer than those above them (the early stop below relies on it)
        stack[sp++] = {far_child, t_split < t0 ? t0 : (t_split > t1 ? t1 : t_split), t1};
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

// The triangles of the leaves, by position in the tree's index list, read through the index list:
// from the triangle buffers (tools and tests: three scattered vertex loads per test), or from the
// triangles packed once per frame as the walk reads them (the tracer: one 40-byte load, from an
// array of one entry per triangle rather than one per leaf reference, docs/kdtree.md).
struct IndexedLeafTriangles {
  const uint32_t* indices;
  TriangleView tris;
  SHEER_CPU_GPU LeafTriangle operator[](uint32_t ref) const {
    uint32_t tri = indices[ref];
    return MakeLeafTriangle(tris.p0[tri], tris.p1[tri], tris.p2[tri], tri);
  }
};

struct PackedLeafTriangles {
  const uint32_t* indices;
  const LeafTriangle* packed;  // per triangle
  SHEER_CPU_GPU const LeafTriangle& operator[](uint32_t ref) const { return packed[indices[ref]]; }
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

// The leaf step of IntersectClosest: tests the leaf's triangles not tested before and returns the
// closest hit so far. A functor whose call is always inlined, as the walk's: a lambda there is
// inlined or not at the compiler's choice, which changed with unrelated code in the same unit
// (docs/kdtree.md, "Traversal").
template <class L>
struct ClosestLeaf {
  const L& leaf_tris;
  const WatertightRay& ray;
  float tmin;
  Hit* hit;
  Mailbox* tested;
  TraversalCounters* counters;
  SHEER_CPU_GPU SHEER_INLINE float operator()(KdNode n, float, float) const {
    uint32_t first = n.TriangleOffset(), last = first + n.TriangleCount();
    for (uint32_t k = first; k < last; ++k) {
      const auto& tri = leaf_tris[k];
      if (tested->Seen(tri.tri)) continue;
      if (IntersectTriangle(ray, tri, tmin, hit)) hit->tri = tri.tri;
    }
    if (counters) counters->triangles += last - first;
    return hit->t;
  }
};

// Closest hit with t in (tmin, tmax); false where the ray hits nothing. A triangle tested once
// is not tested again in a later leaf: its answer cannot change (the test ignores leaf bounds).
// Inlined into every caller, so the closest hit stays in registers and a caller without
// counters has no counting left.
template <class L>
SHEER_CPU_GPU SHEER_INLINE bool IntersectClosest(const KdTreeView& tree, const L& leaf_tris, const Ray& ray, float tmin,
                                                 float tmax, Hit* hit, TraversalCounters* counters = nullptr) {
  hit->t = tmax;
  hit->tri = kNoTriangle;
  WatertightRay wray = MakeWatertightRay(ray);
  if (!wray.valid) {  // a zero direction hits nothing
    hit->t = kInfinity;
    return false;
  }
  Mailbox tested;
  TraverseLeaves(tree, ray, tmin > 0 ? tmin : 0, tmax, ClosestLeaf<L>{leaf_tris, wray, tmin, hit, &tested, counters},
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

// Whether a prepared ray's segment (0, tmax) crosses a triangle where its transmittance is 0: then
// Transmittance is Vec3(0) whatever else lies on the segment.
template <class F>
SHEER_CPU_GPU SHEER_INLINE bool CrossesOpaque(const WatertightRay& ray, const LeafTriangle& tri, float tmax,
                                              F surface_transmittance) {
  Hit hit;
  if (!LineCrossesTriangle(ray, tri, &hit.t, &hit.u, &hit.v) || !(hit.t > 0) || !(hit.t < tmax)) return false;
  hit.tri = tri.tri;
  Vec3 f = surface_transmittance(hit);
  return f.x == 0 && f.y == 0 && f.z == 0;
}

// Product of surface_transmittance(hit) over every surface the ray crosses in (0, tmax), each
// surface once, in one front-to-back walk: each leaf's hits are taken in increasing t up to the
// leaf's far end, and only beyond the last one taken (equal t: the first in the leaf), so a triangle duplicated in
// several leaves, or an edge shared by two triangles, counts once. Vec3(0) at the first opaque surface.
//
// occluder, where given, is a shadow cache (Haines and Greenberg 1986): the leaf reference (position
// in leaf_tris) of a triangle of transmittance 0 that stopped an earlier ray, or kNoTriangle. That
// triangle is tested first; where the segment crosses it the answer is Vec3(0) without a walk, the
// same answer the walk gives (it takes every crossing, opaque ones included, unless a crossing of
// another triangle lies at exactly the same t; docs/kdtree.md, "Traversal"). Otherwise the walk
// runs and, where a triangle of transmittance 0 stops it, *occluder names that triangle's reference.
constexpr int kLeafCrossings = 4;

template <class L, class F>
SHEER_CPU_GPU Vec3 Transmittance(const KdTreeView& tree, const L& leaf_tris, const Ray& ray, float tmax,
                                 F surface_transmittance, uint32_t* occluder = nullptr) {
  WatertightRay wray = MakeWatertightRay(ray);
  if (!wray.valid) return Vec3(1.0f);  // a zero direction crosses nothing
  if (occluder && *occluder != kNoTriangle && CrossesOpaque(wray, leaf_tris[*occluder], tmax, surface_transmittance))
    return Vec3(0.0f);
  Vec3 tr(1.0f);
  float last_t = 0;
  Mailbox missed;  // triangles no later leaf can count: the line misses them, or they lie behind last_t
  // Multiplies in one crossing (from leaf reference ref); false once the product is 0
  auto take = [&](const Hit& hit, uint32_t ref) {
    Vec3 f = surface_transmittance(hit);
    tr *= f;
    last_t = hit.t;
    if (occluder && f.x == 0 && f.y == 0 && f.z == 0) *occluder = ref;
    return !(tr.x == 0 && tr.y == 0 && tr.z == 0);
  };
  TraverseLeaves(tree, ray, 0.0f, tmax, [&](KdNode n, float, float t1) {
    uint32_t first = n.TriangleOffset(), last = first + n.TriangleCount();
    float leaf_end = t1 * (1 + kIntervalSlack);
    leaf_end = leaf_end < tmax ? leaf_end : tmax;
    // The leaf's crossings, sorted by t in one pass where at most kLeafCrossings are found (a
    // plain array: Hit's default values would cost four stores per entry and leaf)
    struct Crossing {
      float t, u, v;
      uint32_t tri, ref;
    } crossing[kLeafCrossings];
    int crossings = 0;
    bool overflow = false;
    for (uint32_t k = first; k < last; ++k) {
      const auto& tri = leaf_tris[k];
      if (missed.Has(tri.tri)) continue;
      Hit hit;
      if (!LineCrossesTriangle(wray, tri, &hit.t, &hit.u, &hit.v) || !(hit.t > last_t)) {
        missed.Add(tri.tri);
        continue;
      }
      if (!(hit.t < leaf_end)) continue;
      hit.tri = tri.tri;
      if (crossings == kLeafCrossings) {
        overflow = true;
        break;
      }
      int j = crossings++;
      for (; j > 0 && crossing[j - 1].t > hit.t; --j) crossing[j] = crossing[j - 1];
      crossing[j] = {hit.t, hit.u, hit.v, hit.tri, k};
    }
    if (!overflow) {
      for (int j = 0; j < crossings; ++j) {
        const Crossing& c = crossing[j];
        if (c.t > last_t && !take(Hit{c.t, c.u, c.v, c.tri}, c.ref)) return -1.0f;
      }
      return tmax;
    }
    // Many crossings in one leaf: take them nearest first, one pass each
    for (;;) {
      Hit hit;
      hit.t = leaf_end;
      uint32_t ref = kNoTriangle;
      for (uint32_t k = first; k < last; ++k) {
        const auto& tri = leaf_tris[k];
        if (IntersectTriangle(wray, tri, last_t, &hit)) {
          hit.tri = tri.tri;
          ref = k;
        }
      }
      if (hit.tri == kNoTriangle) return tmax;
      if (!take(hit, ref)) return -1.0f;
    }
  });
  return tr.x == 0 && tr.y == 0 && tr.z == 0 ? Vec3(0.0f) : tr;
}

template <class F>
SHEER_CPU_GPU Vec3 Transmittance(const KdTreeView& tree, const TriangleView& tris, const Ray& ray, float tmax,
                                 F surface_transmittance, uint32_t* occluder = nullptr) {
  return Transmittance(tree, IndexedLeafTriangles{tree.indices, tris}, ray, tmax, surface_transmittance, occluder);
}

// Packs every triangle as the walk reads it (out holds tris.count entries).
template <class B>
void PackTriangles(const TriangleView& tris, LeafTriangle* out) {
  ParallelFor<B>("kdtree.pack_triangles", tris.count, [=] SHEER_CPU_GPU(int64_t i) {
    out[i] = MakeLeafTriangle(tris.p0[i], tris.p1[i], tris.p2[i], uint32_t(i));
  });
}

}  // namespace sheer
