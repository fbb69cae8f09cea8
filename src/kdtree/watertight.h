// The watertight ray-triangle test of Woop, Benthin and Wald 2013, one triangle at a time;
// compiled by both backends.
#pragma once

#include <cstdint>

#include "base/math.h"

namespace sheer {

constexpr uint32_t kNoTriangle = 0xffffffffu;

struct Hit {
  float t = kInfinity;
  float u = 0, v = 0;  // barycentric weights of p1 and p2
  uint32_t tri = kNoTriangle;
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

}  // namespace sheer
