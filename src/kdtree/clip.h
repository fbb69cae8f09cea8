// Clipping a triangle to a box (Sutherland-Hodgman): the box of the part of a triangle inside a
// node, which is what both builders split once a triangle straddles a plane.
#pragma once

#include "base/math.h"

namespace sheer {

namespace clip {

// A clipped triangle has at most 9 vertices.
constexpr int kMaxVertices = 16;

// Clips the polygon poly[0..n) to box in place (Sutherland-Hodgman); returns the new vertex count.
// Planes every vertex lies inside of are skipped.
SHEER_CPU_GPU inline int ClipPolygonToBox(Vec3* poly, int n, const Aabb& box) {
  Vec3 next[kMaxVertices];
  for (int plane = 0; plane < 6 && n > 0; ++plane) {
    int axis = plane >> 1;
    bool upper = plane & 1;
    float v = upper ? box.hi[axis] : box.lo[axis];
    bool all_in = true;
    for (int i = 0; i < n; ++i) all_in = all_in && (upper ? poly[i][axis] <= v : poly[i][axis] >= v);
    if (all_in) continue;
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
  return n;
}

// A box grown over points, widened at the end by a few ulps of its largest coordinate (then kept
// inside the clip box) so rounding never drops a sliver of the triangle.
struct WidenedBox {
  Aabb box;
  SHEER_CPU_GPU void Grow(const Vec3& p) {
    for (int a = 0; a < 3; ++a) {
      box.lo[a] = p[a] < box.lo[a] ? p[a] : box.lo[a];
      box.hi[a] = p[a] > box.hi[a] ? p[a] : box.hi[a];
    }
  }
  SHEER_CPU_GPU Aabb Within(const Aabb& clip) const {
    Aabb r;
    if (box.Empty()) return r;
    float scale = 0;
    for (int a = 0; a < 3; ++a) {
      float lo = box.lo[a], hi = box.hi[a];
      float m = lo < 0 ? -lo : lo;
      m = hi > m ? hi : (-hi > m ? -hi : m);
      scale = m > scale ? m : scale;
    }
    float e = 4e-7f * scale;
    for (int a = 0; a < 3; ++a) {
      float lo = box.lo[a] - e, hi = box.hi[a] + e;
      r.lo[a] = lo > clip.lo[a] ? lo : clip.lo[a];
      r.hi[a] = hi < clip.hi[a] ? hi : clip.hi[a];
    }
    return r;
  }
};

}  // namespace clip

// Box of the polygon triangle(v0, v1, v2) ∩ box, or an empty box where they do not meet, widened
// by a few ulps off the clip planes (then kept inside box).
SHEER_CPU_GPU inline Aabb ClipTriangleToBox(Vec3 v0, Vec3 v1, Vec3 v2, const Aabb& box) {
  Vec3 poly[clip::kMaxVertices];
  poly[0] = v0;
  poly[1] = v1;
  poly[2] = v2;
  int n = clip::ClipPolygonToBox(poly, 3, box);
  clip::WidenedBox r;
  for (int i = 0; i < n; ++i) r.Grow(poly[i]);
  return r.Within(box);
}

// Boxes of triangle(v0, v1, v2) ∩ box on each side of the plane x[axis] = split, clipping the
// polygon to the box once and splitting it along the plane (each widened as ClipTriangleToBox's).
SHEER_CPU_GPU inline void SplitClippedTriangle(Vec3 v0, Vec3 v1, Vec3 v2, const Aabb& box, int axis, float split,
                                               Aabb* below, Aabb* above) {
  Vec3 poly[clip::kMaxVertices];
  poly[0] = v0;
  poly[1] = v1;
  poly[2] = v2;
  int n = clip::ClipPolygonToBox(poly, 3, box);
  clip::WidenedBox b, a;
  for (int i = 0; i < n; ++i) {
    Vec3 p = poly[i], q = poly[i + 1 == n ? 0 : i + 1];
    if (p[axis] <= split) b.Grow(p);
    if (p[axis] >= split) a.Grow(p);
    // An edge crossing the plane adds its crossing point to both sides
    if ((p[axis] < split && q[axis] > split) || (p[axis] > split && q[axis] < split)) {
      float t = (split - p[axis]) / (q[axis] - p[axis]);
      Vec3 x = p + (q - p) * t;
      x[axis] = split;
      b.Grow(x);
      a.Grow(x);
    }
  }
  Aabb cell_below = box, cell_above = box;
  cell_below.hi[axis] = split;
  cell_above.lo[axis] = split;
  *below = b.Within(cell_below);
  *above = a.Within(cell_above);
}

}  // namespace sheer
