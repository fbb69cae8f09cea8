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
// shear that make its direction +z, computed once per ray rather than once per triangle.
struct WatertightRay {
  Vec3 o;
  int kx = 0, ky = 1, kz = 2;
  float sx = 0, sy = 0, sz = 0;
  bool valid = false;  // false for a zero direction, which hits nothing
};

SHEER_CPU_GPU inline WatertightRay MakeWatertightRay(const Ray& ray) {
  WatertightRay w;
  w.o = ray.o;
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
  w.sx = ray.d[w.kx] / ray.d[w.kz];
  w.sy = ray.d[w.ky] / ray.d[w.kz];
  w.sz = 1.0f / ray.d[w.kz];
  w.valid = true;
  return w;
}

// The edge functions again in double, for the rare ray that passes exactly through an edge.
SHEER_CPU_GPU inline void EdgeFunctionsInDouble(float ax, float ay, float bx, float by, float cx, float cy, float* u,
                                                float* v, float* w) {
  *u = float(double(cx) * double(by) - double(cy) * double(bx));
  *v = float(double(ax) * double(cy) - double(ay) * double(cx));
  *w = float(double(bx) * double(ay) - double(by) * double(ax));
}

// Watertight ray-triangle test of a prepared ray. Records a hit with t in (tmin, hit->t).
SHEER_CPU_GPU SHEER_INLINE bool IntersectTriangle(const WatertightRay& ray, Vec3 p0, Vec3 p1, Vec3 p2, float tmin,
                                                  Hit* hit) {
  if (!ray.valid) return false;
  int kx = ray.kx, ky = ray.ky, kz = ray.kz;
  float sx = ray.sx, sy = ray.sy, sz = ray.sz;
  Vec3 a = p0 - ray.o, b = p1 - ray.o, c = p2 - ray.o;
  // Shear the vertices into ray space
  float ax = a[kx] - sx * a[kz], ay = a[ky] - sy * a[kz];
  float bx = b[kx] - sx * b[kz], by = b[ky] - sy * b[kz];
  float cx = c[kx] - sx * c[kz], cy = c[ky] - sy * c[kz];
  // Scaled barycentric coordinates, in double where an edge passes exactly through the ray
  float u = cx * by - cy * bx;
  float v = ax * cy - ay * cx;
  float w = bx * ay - by * ax;
  if (u == 0 || v == 0 || w == 0) EdgeFunctionsInDouble(ax, ay, bx, by, cx, cy, &u, &v, &w);
  if ((u < 0 || v < 0 || w < 0) && (u > 0 || v > 0 || w > 0)) return false;
  float det = u + v + w;
  if (det == 0) return false;
  float az = sz * a[kz], bz = sz * b[kz], cz = sz * c[kz];
  float t_scaled = u * az + v * bz + w * cz;
  float inv_det = 1.0f / det;
  float t = t_scaled * inv_det;
  if (!(t > tmin) || !(t < hit->t)) return false;
  hit->t = t;
  hit->u = v * inv_det;
  hit->v = w * inv_det;
  return true;
}

// Watertight ray-triangle test. Records a hit with t in (tmin, hit->t).
SHEER_CPU_GPU inline bool IntersectTriangle(const Ray& ray, Vec3 p0, Vec3 p1, Vec3 p2, float tmin, Hit* hit) {
  return IntersectTriangle(MakeWatertightRay(ray), p0, p1, p2, tmin, hit);
}

// Parametric interval of a ray inside a box; false where it misses. Zero direction components
// are handled by the origin's position, never by 0 * inf.
SHEER_CPU_GPU inline bool RayBoxInterval(const Ray& ray, const Aabb& box, float* t0, float* t1) {
  float tn = *t0, tf = *t1;
  for (int a = 0; a < 3; ++a) {
    float o = ray.o[a], d = ray.d[a];
    if (d == 0) {
      if (o < box.lo[a] || o > box.hi[a]) return false;
      continue;
    }
    float inv = 1.0f / d;
    float ta = (box.lo[a] - o) * inv, tb = (box.hi[a] - o) * inv;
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
SHEER_CPU_GPU void TraverseLeaves(const KdTreeView& tree, const Ray& ray, float t0, float t1, F leaf,
                                  TraversalCounters* counters = nullptr) {
  if (tree.node_count == 0 || tree.bounds.Empty() || !RayBoxInterval(ray, tree.bounds, &t0, &t1)) return;
  struct Entry {
    uint32_t node;
    float t0, t1;
  };
  Entry stack[kTraversalStackSize];
  int sp = 0;
  uint32_t node = 0;
  for (;;) {
    KdNode n = tree.nodes[node];
    if (counters) counters->nodes++;
    if (!n.IsLeaf()) {
      // Order the children front to back
      int a = n.Axis();
      float split = n.Split();
      float o = ray.o[a], d = ray.d[a];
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
      float t_split = (split - o) / d;
      bool below_first = o < split || (o == split && d < 0);
      uint32_t near_child = below_first ? left : right, far_child = below_first ? right : left;
      if (t_split <= 0 || t_split > t1 * (1 + kIntervalSlack)) {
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

// Closest hit with t in (tmin, tmax); false where the ray hits nothing.
SHEER_CPU_GPU inline bool IntersectClosest(const KdTreeView& tree, const TriangleView& tris, const Ray& ray, float tmin,
                                           float tmax, Hit* hit, TraversalCounters* counters = nullptr) {
  hit->t = tmax;
  hit->tri = kNoTriangle;
  WatertightRay wray = MakeWatertightRay(ray);
  TraverseLeaves(
      tree, ray, tmin > 0 ? tmin : 0, tmax,
      [&](KdNode n, float, float) {
        // Test the leaf's triangles
        uint32_t count = n.TriangleCount();
        const uint32_t* ids = tree.indices + n.TriangleOffset();
        for (uint32_t k = 0; k < count; ++k) {
          uint32_t tri = ids[k];
          if (IntersectTriangle(wray, tris.p0[tri], tris.p1[tri], tris.p2[tri], tmin, hit)) hit->tri = tri;
        }
        if (counters) counters->triangles += count;
        return hit->t;
      },
      counters);
  if (hit->tri == kNoTriangle) {
    hit->t = kInfinity;
    return false;
  }
  return true;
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

template <class F>
SHEER_CPU_GPU Vec3 Transmittance(const KdTreeView& tree, const TriangleView& tris, const Ray& ray, float tmax,
                                 F surface_transmittance) {
  Vec3 tr(1.0f);
  float last_t = 0;
  int surfaces = 0;
  WatertightRay wray = MakeWatertightRay(ray);
  TraverseLeaves(tree, ray, 0.0f, tmax, [&](KdNode n, float, float t1) {
    uint32_t count = n.TriangleCount();
    const uint32_t* ids = tree.indices + n.TriangleOffset();
    float leaf_end = t1 * (1 + kIntervalSlack);
    leaf_end = leaf_end < tmax ? leaf_end : tmax;
    // The leaf's crossings, sorted by t in one pass where at most kLeafCrossings are found
    Hit crossing[kLeafCrossings];
    int crossings = 0;
    bool overflow = false;
    for (uint32_t k = 0; k < count; ++k) {
      uint32_t tri = ids[k];
      Hit hit;
      hit.t = leaf_end;
      if (!IntersectTriangle(wray, tris.p0[tri], tris.p1[tri], tris.p2[tri], last_t, &hit)) continue;
      hit.tri = tri;
      if (crossings == kLeafCrossings) {
        overflow = true;
        break;
      }
      int j = crossings++;
      for (; j > 0 && crossing[j - 1].t > hit.t; --j) crossing[j] = crossing[j - 1];
      crossing[j] = hit;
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
      for (uint32_t k = 0; k < count; ++k) {
        uint32_t tri = ids[k];
        if (IntersectTriangle(wray, tris.p0[tri], tris.p1[tri], tris.p2[tri], last_t, &hit)) hit.tri = tri;
      }
      if (hit.tri == kNoTriangle) return tmax;
      tr *= surface_transmittance(hit);
      last_t = hit.t;
      if ((tr.x == 0 && tr.y == 0 && tr.z == 0) || ++surfaces == kMaxTransmittanceSurfaces) return -1.0f;
    }
  });
  return tr.x == 0 && tr.y == 0 && tr.z == 0 ? Vec3(0.0f) : tr;
}

}  // namespace sheer
