// Clipping a triangle to a box (Sutherland-Hodgman): the box of the part of a triangle inside a
// node, which is what both builders split once a triangle straddles a plane.
#pragma once

#include "base/math.h"

namespace sheer {

namespace clip {

// A clipped triangle has at most 9 vertices.
constexpr int kMaxVertices = 16;

// A polygon's vertex with its coordinates in an array, so a plane's axis picks one by address, as
// TraverseLeaves keeps the ray by axis (Vec3's index is a choice among three members, a branch or a
// select at every use).
struct Vertex {
  float c[3];
};

SHEER_CPU_GPU inline Vertex MakeVertex(const Vec3& p) { return Vertex{{p.x, p.y, p.z}}; }

// Where edge pq crosses the plane x[axis] = s (p and q on either side of it), exactly on the plane.
SHEER_CPU_GPU inline Vertex Crossing(const Vertex& p, const Vertex& q, int axis, float s) {
  float t = (s - p.c[axis]) / (q.c[axis] - p.c[axis]);
  Vertex x;
  for (int a = 0; a < 3; ++a) x.c[a] = p.c[a] + (q.c[a] - p.c[a]) * t;
  x.c[axis] = s;
  return x;
}

// The polygon triangle(v0, v1, v2) ∩ box (Sutherland-Hodgman): its vertices v[0, n), in one of
// the two buffers the planes write into in turn (a local, never copied). Planes every vertex lies
// inside of are skipped; up to the first plane some vertex lies outside of, the polygon is the
// triangle, and its box tells that plane (no NaN: every vertex is inside of a plane exactly when
// the box is).
struct ClippedTriangle {
  Vertex buffers[2][kMaxVertices];
  const Vertex* v;
  int n = 3;
  SHEER_CPU_GPU ClippedTriangle(Vec3 v0, Vec3 v1, Vec3 v2, const Aabb& box) {
    Vertex* poly = buffers[0];
    Vertex* spare = buffers[1];
    poly[0] = MakeVertex(v0);
    poly[1] = MakeVertex(v1);
    poly[2] = MakeVertex(v2);
    const float bound[6] = {box.lo.x, box.hi.x, box.lo.y, box.hi.y, box.lo.z, box.hi.z};
    Vertex lo = poly[0], hi = poly[0];
    for (int i = 1; i < 3; ++i)
      for (int a = 0; a < 3; ++a) {
        lo.c[a] = poly[i].c[a] < lo.c[a] ? poly[i].c[a] : lo.c[a];
        hi.c[a] = poly[i].c[a] > hi.c[a] ? poly[i].c[a] : hi.c[a];
      }
    int first = 0;
    while (first < 6 && (first & 1 ? hi.c[first >> 1] <= bound[first] : lo.c[first >> 1] >= bound[first])) ++first;
    for (int plane = first; plane < 6 && n > 0; ++plane) {
      int axis = plane >> 1;
      bool upper = plane & 1;
      float b = bound[plane];
      bool all_in = true;
      for (int i = 0; i < n; ++i) all_in &= upper ? poly[i].c[axis] <= b : poly[i].c[axis] >= b;
      if (all_in) continue;
      int m = 0;
      for (int i = 0; i < n; ++i) {
        const Vertex& p = poly[i];
        const Vertex& q = poly[i + 1 == n ? 0 : i + 1];
        float pa = p.c[axis], qa = q.c[axis];
        bool p_in = upper ? pa <= b : pa >= b;
        bool q_in = upper ? qa <= b : qa >= b;
        if (p_in && m < kMaxVertices) spare[m++] = p;
        if (p_in != q_in && m < kMaxVertices) spare[m++] = Crossing(p, q, axis, b);
      }
      Vertex* done = spare;
      spare = poly;
      poly = done;
      n = m;
    }
    v = poly;
  }
  ClippedTriangle(const ClippedTriangle&) = delete;
  ClippedTriangle& operator=(const ClippedTriangle&) = delete;
};

// A box grown over points, widened at the end by a few ulps of its largest coordinate (then kept
// inside the clip box) so rounding never drops a sliver of the triangle.
struct WidenedBox {
  Aabb box;
  SHEER_CPU_GPU void Grow(const Vertex& p) {
    for (int a = 0; a < 3; ++a) {
      box.lo[a] = p.c[a] < box.lo[a] ? p.c[a] : box.lo[a];
      box.hi[a] = p.c[a] > box.hi[a] ? p.c[a] : box.hi[a];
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
  clip::ClippedTriangle poly(v0, v1, v2, box);
  clip::WidenedBox r;
  for (int i = 0; i < poly.n; ++i) r.Grow(poly.v[i]);
  return r.Within(box);
}

// Boxes of triangle(v0, v1, v2) ∩ box on each side of the plane x[axis] = split, clipping the
// polygon to the box once and splitting it along the plane (each widened as ClipTriangleToBox's).
SHEER_CPU_GPU inline void SplitClippedTriangle(Vec3 v0, Vec3 v1, Vec3 v2, const Aabb& box, int axis, float split,
                                               Aabb* below, Aabb* above) {
  clip::ClippedTriangle poly(v0, v1, v2, box);
  clip::WidenedBox b, a;
  for (int i = 0; i < poly.n; ++i) {
    const clip::Vertex& p = poly.v[i];
    const clip::Vertex& q = poly.v[i + 1 == poly.n ? 0 : i + 1];
    float pa = p.c[axis], qa = q.c[axis];
    if (pa <= split) b.Grow(p);
    if (pa >= split) a.Grow(p);
    // An edge crossing the plane adds its crossing point to both sides
    if ((pa < split && qa > split) || (pa > split && qa < split)) {
      clip::Vertex x = clip::Crossing(p, q, axis, split);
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
