#include "viewer/kdtree_boxes.h"

#include <algorithm>
#include <cmath>

namespace sheer {

bool SegmentOverlapsBox(const Ray& ray, float tmin, float tmax, const Aabb& box) {
  if (box.Empty()) return false;
  for (int a = 0; a < 3; ++a) {
    float o = ray.o[a], d = ray.d[a];
    if (d == 0) {
      if (o < box.lo[a] || o > box.hi[a]) return false;
      continue;
    }
    float t0 = (box.lo[a] - o) / d, t1 = (box.hi[a] - o) / d;
    if (t0 > t1) std::swap(t0, t1);
    tmin = std::max(tmin, t0);
    tmax = std::min(tmax, t1);
    if (tmin > tmax) return false;
  }
  return true;
}

std::vector<uint32_t> NodesVisited(const std::vector<KdNodeBox>& boxes, const Ray& ray, float t_hit) {
  std::vector<uint32_t> visited;
  for (uint32_t i = 0; i < boxes.size(); ++i)
    if (SegmentOverlapsBox(ray, 0.0f, t_hit, boxes[i].box)) visited.push_back(i);
  return visited;
}

float ClosestHitDistance(const Triangles& triangles, const Ray& ray) {
  float closest = kInfinity;
  for (size_t i = 0; i < triangles.size(); ++i) {
    // Moller-Trumbore
    Vec3 e1 = triangles.p1[i] - triangles.p0[i], e2 = triangles.p2[i] - triangles.p0[i];
    Vec3 pv = Cross(ray.d, e2);
    float det = Dot(e1, pv);
    if (std::fabs(det) < 1e-12f) continue;
    float inv = 1.0f / det;
    Vec3 tv = ray.o - triangles.p0[i];
    float u = Dot(tv, pv) * inv;
    if (u < 0 || u > 1) continue;
    Vec3 qv = Cross(tv, e1);
    float v = Dot(ray.d, qv) * inv;
    if (v < 0 || u + v > 1) continue;
    float t = Dot(e2, qv) * inv;
    if (t > 0 && t < closest) closest = t;
  }
  return closest;
}

}  // namespace sheer
