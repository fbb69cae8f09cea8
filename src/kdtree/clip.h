// Clipping a triangle to a box (Sutherland-Hodgman): the box of the part of a triangle inside a
// node, which is what both builders split once a triangle straddles a plane.
#pragma once

#include "base/math.h"

namespace sheer {

// Box of the polygon triangle(a, b, c) ∩ box, or an empty box where they do not meet. A clipped
// triangle has at most 9 vertices; the result is widened by a few ulps off the clip planes (then
// kept inside box) so rounding never drops a sliver of the triangle.
SHEER_CPU_GPU inline Aabb ClipTriangleToBox(Vec3 a, Vec3 b, Vec3 c, const Aabb& box) {
  constexpr int kMaxVertices = 16;
  Vec3 poly[kMaxVertices], next[kMaxVertices];
  poly[0] = a;
  poly[1] = b;
  poly[2] = c;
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
  for (int i = 0; i < n; ++i) r.Grow(poly[i]);
  float e = 4e-7f * fmaxf(MaxComponent(Abs(r.lo)), MaxComponent(Abs(r.hi)));
  r.lo -= Vec3(e);
  r.hi += Vec3(e);
  return Intersection(r, box);
}

}  // namespace sheer
