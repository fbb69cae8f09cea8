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

// Watertight ray-triangle test (Woop, Benthin, Wald 2013). Records a hit with t in (tmin, hit->t).
SHEER_CPU_GPU inline bool IntersectTriangle(const Ray& ray, Vec3 p0, Vec3 p1, Vec3 p2, float tmin, Hit* hit) {
  // Permute so the ray's largest direction component is z
  Vec3 ad = Abs(ray.d);
  int kz = MaxAxis(ad);
  if (ad[kz] == 0) return false;
  int kx = kz + 1 == 3 ? 0 : kz + 1;
  int ky = kx + 1 == 3 ? 0 : kx + 1;
  if (ray.d[kz] < 0) {
    int k = kx;
    kx = ky;
    ky = k;
  }
  float sx = ray.d[kx] / ray.d[kz];
  float sy = ray.d[ky] / ray.d[kz];
  float sz = 1.0f / ray.d[kz];
  Vec3 a = p0 - ray.o, b = p1 - ray.o, c = p2 - ray.o;
  // Shear the vertices into ray space
  float ax = a[kx] - sx * a[kz], ay = a[ky] - sy * a[kz];
  float bx = b[kx] - sx * b[kz], by = b[ky] - sy * b[kz];
  float cx = c[kx] - sx * c[kz], cy = c[ky] - sy * c[kz];
  // Scaled barycentric coordinates, in double where an edge passes exactly through the ray
  float u = cx * by - cy * bx;
  float v = ax * cy - ay * cx;
  float w = bx * ay - by * ax;
  if (u == 0 || v == 0 || w == 0) {
    u = float(double(cx) * double(by) - double(cy) * double(bx));
    v = float(double(ax) * double(cy) - double(ay) * double(cx));
    w = float(double(bx) * double(ay) - double(by) * double(ax));
  }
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

// Closest hit with t in (tmin, tmax); false where the ray hits nothing.
SHEER_CPU_GPU inline bool IntersectClosest(const KdTreeView& tree, const TriangleView& tris, const Ray& ray, float tmin,
                                           float tmax, Hit* hit, TraversalCounters* counters = nullptr) {
  hit->t = tmax;
  hit->tri = kNoTriangle;
  float t0 = tmin > 0 ? tmin : 0, t1 = tmax;
  if (tree.node_count == 0 || tree.bounds.Empty() || !RayBoxInterval(ray, tree.bounds, &t0, &t1)) return false;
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
    // Test the leaf's triangles
    uint32_t count = n.TriangleCount();
    const uint32_t* ids = tree.indices + n.TriangleOffset();
    for (uint32_t k = 0; k < count; ++k) {
      uint32_t tri = ids[k];
      if (counters) counters->triangles++;
      if (IntersectTriangle(ray, tris.p0[tri], tris.p1[tri], tris.p2[tri], tmin, hit)) hit->tri = tri;
    }
    // Next node front to back; stop once it starts beyond the closest hit
    bool found = false;
    while (sp > 0) {
      Entry e = stack[--sp];
      if (e.t0 > hit->t * (1 + kIntervalSlack)) {
        sp = 0;
        break;
      }
      node = e.node;
      t0 = e.t0;
      t1 = e.t1;
      found = true;
      break;
    }
    if (!found) break;
  }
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
// surface once: successive closest hits with increasing t, so a triangle duplicated in several
// leaves, or an edge shared by two triangles, counts once. Vec3(0) at the first opaque surface.
constexpr int kMaxTransmittanceSurfaces = 256;

template <class F>
SHEER_CPU_GPU Vec3 Transmittance(const KdTreeView& tree, const TriangleView& tris, const Ray& ray, float tmax,
                                 F surface_transmittance) {
  Vec3 tr(1.0f);
  float t = 0;
  for (int k = 0; k < kMaxTransmittanceSurfaces; ++k) {
    Hit hit;
    if (!IntersectClosest(tree, tris, ray, t, tmax, &hit)) return tr;
    tr *= surface_transmittance(hit);
    if (tr.x == 0 && tr.y == 0 && tr.z == 0) return Vec3(0.0f);
    t = hit.t;
  }
  return tr;
}

}  // namespace sheer
