// Clipping a triangle to a box (Sutherland-Hodgman): the box of the part of a triangle inside a
// node, which is what both builders split once a triangle straddles a plane.
#pragma once

#include "base/math.h"

namespace sheer {

// Box of the polygon triangle(v0, v1, v2) ∩ box, or an empty box where they do not meet. A clipped
// triangle has at most 9 vertices; the result is widened by a few ulps off the clip planes (then
// kept inside box) so rounding never drops a sliver of the triangle.
SHEER_CPU_GPU inline Aabb ClipTriangleToBox(Vec3 v0, Vec3 v1, Vec3 v2, const Aabb& box) {
  constexpr int kMaxVertices = 16;
  Vec3 poly[kMaxVertices], next[kMaxVertices];
  poly[0] = v0;
  poly[1] = v1;
  poly[2] = v2;
  int n = 3;
  for (int plane = 0; plane < 6 && n > 0; ++plane) {
    int axis = plane >> 1;
    bool upper = plane & 1;
    float v = upper ? box.hi[axis] : box.lo[axis];
    int m = 0;
    for (int i = 0; i < n; ++i) {
      Vec3 p = poly[i], q = poly[i + 1 == n ? 0 : i + 1];
      bool p_in = upper ? p[axis] <= v : p[axis] >= v;
      bool q_in = upper ? q[axis] <= v : q[axis] >= v;
      if (p_in && m < kMaxVertices) next[m++] = p;
      if (p_in != q_in && m < kMaxVertices) {
        float t = (v - p[axis]) / (q[axis] - p[axis]);
        Vec3 x = p + (q - p) * t;
        x[axis] = v;
        next[m++] = x;
      }
    }
    for (int i = 0; i < m; ++i) poly[i] = next[i];
    n = m;
  }
  Aabb r;
  if (n == 0) return r;
  // Box of the polygon (plain comparisons: no NaN can reach here, and they inline)
  float scale = 0;
  for (int a = 0; a < 3; ++a) {
    float lo = poly[0][a], hi = lo;
    for (int i = 1; i < n; ++i) {
      float x = poly[i][a];
      lo = x < lo ? x : lo;
      hi = x > hi ? x : hi;
    }
    r.lo[a] = lo;
    r.hi[a] = hi;
    float m = lo < 0 ? -lo : lo;
    m = hi > m ? hi : (-hi > m ? -hi : m);
    scale = m > scale ? m : scale;
  }
  float e = 4e-7f * scale;
  for (int a = 0; a < 3; ++a) {
    float lo = r.lo[a] - e, hi = r.hi[a] + e;
    r.lo[a] = lo > box.lo[a] ? lo : box.lo[a];
    r.hi[a] = hi < box.hi[a] ? hi : box.hi[a];
  }
  return r;
}

}  // namespace sheer
