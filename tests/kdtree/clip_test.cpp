// Clipping a triangle to a box (kdtree/clip.h): the clipped box is the exact box of the part of
// the triangle inside the box (computed apart, in double, from where that part's corners can lie)
// within a few ulps, and holds every sampled point of it; a split's two boxes are those of the
// parts on each side of the plane.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "base/rng.h"
#include "kdtree/clip.h"

namespace sheer {
namespace {

constexpr int kGrid = 64;  // samples per edge of the triangle

struct Triangle {
  Vec3 p0, p1, p2;
};

// Points of the triangle on a barycentric grid (its vertices and edges included).
std::vector<Vec3> Samples(const Triangle& t) {
  std::vector<Vec3> points;
  for (int i = 0; i <= kGrid; ++i)
    for (int j = 0; i + j <= kGrid; ++j) {
      float u = float(i) / kGrid, v = float(j) / kGrid;
      points.push_back(t.p0 * (1 - u - v) + t.p1 * u + t.p2 * v);
    }
  return points;
}

bool Inside(const Vec3& p, const Aabb& b) {
  for (int a = 0; a < 3; ++a)
    if (!(p[a] >= b.lo[a] && p[a] <= b.hi[a])) return false;
  return true;
}

// The box of triangle t inside box b, in double, from the points where the polygon t ∩ b can
// have its corners: t's vertices, t's edges through b's face planes, b's edges through t (each
// kept where it lies in b, within a relative 1e-9).
struct DAabb {
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  bool Empty() const { return lo[0] > hi[0]; }
};

using D3 = std::array<double, 3>;

D3 ToD3(Vec3 p) { return D3{p.x, p.y, p.z}; }
D3 Sub(const D3& a, const D3& b) { return D3{a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double Dot(const D3& a, const D3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
D3 Cross(const D3& a, const D3& b) {
  return D3{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

DAabb ExactClip(const Triangle& t, const Aabb& b) {
  D3 v[3] = {ToD3(t.p0), ToD3(t.p1), ToD3(t.p2)};
  double scale = 1;
  for (int a = 0; a < 3; ++a) scale = std::max({scale, std::fabs(double(b.lo[a])), std::fabs(double(b.hi[a]))});
  double eps = 1e-9 * scale;
  DAabb r;
  auto take = [&](const D3& p) {
    for (int a = 0; a < 3; ++a)
      if (p[a] < b.lo[a] - eps || p[a] > b.hi[a] + eps) return;
    for (int a = 0; a < 3; ++a) {
      r.lo[a] = std::min(r.lo[a], std::max(p[a], double(b.lo[a])));
      r.hi[a] = std::max(r.hi[a], std::min(p[a], double(b.hi[a])));
    }
  };
  for (int i = 0; i < 3; ++i) {
    take(v[i]);
    const D3 &p = v[i], &q = v[(i + 1) % 3];
    for (int a = 0; a < 3; ++a)
      for (double plane : {double(b.lo[a]), double(b.hi[a])}) {
        double s = p[a] == q[a] ? -1 : (plane - p[a]) / (q[a] - p[a]);
        if (!(s >= 0 && s <= 1)) continue;
        D3 x;
        for (int c = 0; c < 3; ++c) x[c] = p[c] + (q[c] - p[c]) * s;
        x[a] = plane;
        take(x);
      }
  }
  // b's edges (along axis a, at the corners of the other two) through the triangle
  D3 n = Cross(Sub(v[1], v[0]), Sub(v[2], v[0]));
  for (int a = 0; a < 3; ++a) {
    if (n[a] == 0) continue;
    int u = (a + 1) % 3, w = (a + 2) % 3;
    for (double cu : {double(b.lo[u]), double(b.hi[u])})
      for (double cw : {double(b.lo[w]), double(b.hi[w])}) {
        D3 x;
        x[u] = cu;
        x[w] = cw;
        x[a] = v[0][a] - (n[u] * (cu - v[0][u]) + n[w] * (cw - v[0][w])) / n[a];
        // Inside the triangle: on the normal's side of each edge (within rounding)
        bool inside = true;
        for (int i = 0; i < 3; ++i) {
          D3 e = Sub(v[(i + 1) % 3], v[i]), h = Sub(x, v[i]);
          inside = inside && Dot(Cross(e, h), n) >= -1e-12 * std::sqrt(Dot(e, e) * Dot(h, h) * Dot(n, n));
        }
        if (inside) take(x);
      }
  }
  return r;
}

// The clipped box `got` of triangle t in box clip: within clip, it holds every sampled point of t
// inside clip, and each face lies within 1e-5 of the scale of the exact box's (the clipping widens
// its box by a few ulps); empty where the exact box is, but for a touch (within the same slack).
void ExpectClippedBox(const Triangle& t, const Aabb& clip, const Aabb& got, const char* what, int trial) {
  DAabb exact = ExactClip(t, clip);
  float scale = std::max({1.0f, MaxComponent(Abs(clip.lo)), MaxComponent(Abs(clip.hi))});
  double slack = 1e-5 * scale;
  if (exact.Empty()) {
    if (got.Empty()) return;
    for (int a = 0; a < 3; ++a) EXPECT_LE(got.hi[a] - got.lo[a], slack) << what << " " << trial;
    return;
  }
  ASSERT_FALSE(got.Empty()) << what << " " << trial;
  for (const Vec3& p : Samples(t)) {
    if (Inside(p, clip)) {
      ASSERT_TRUE(Inside(p, got)) << what << " " << trial;
    }
  }
  for (int a = 0; a < 3; ++a) {
    EXPECT_GE(got.lo[a], clip.lo[a]) << what << " " << trial << " axis " << a;
    EXPECT_LE(got.hi[a], clip.hi[a]) << what << " " << trial << " axis " << a;
    EXPECT_NEAR(got.lo[a], exact.lo[a], slack) << what << " " << trial << " axis " << a;
    EXPECT_NEAR(got.hi[a], exact.hi[a], slack) << what << " " << trial << " axis " << a;
  }
}

Vec3 RandomPoint(Rng& rng) { return Vec3(rng.Uniform(), rng.Uniform(), rng.Uniform()) * 2.0f - Vec3(1.0f); }

// A box that cuts the triangle somewhere: around a point of it, of random size per axis, sometimes
// holding the whole triangle, sometimes with a face exactly on a vertex.
Aabb RandomBox(Rng& rng, const Triangle& t) {
  float u = rng.Uniform(), v = rng.Uniform() * (1 - u);
  Vec3 c = t.p0 * (1 - u - v) + t.p1 * u + t.p2 * v;
  Aabb b;
  for (int a = 0; a < 3; ++a) {
    float below = rng.Uniform() < 0.15f ? 3.0f : rng.Uniform() * 0.8f;
    float above = rng.Uniform() < 0.15f ? 3.0f : rng.Uniform() * 0.8f;
    b.lo[a] = c[a] - below;
    b.hi[a] = c[a] + above;
  }
  if (rng.Uniform() < 0.2f) b.lo[0] = t.p1.x;  // a face through a vertex
  if (rng.Uniform() < 0.2f) b.hi[1] = t.p2.y;
  if (rng.Uniform() < 0.2f) b.hi[2] = t.p0.z - 5e-4f;  // a vertex just outside
  b.hi[2] = std::max(b.hi[2], b.lo[2]);
  return b;
}

TEST(Clip, BoxOfTheTriangleInsideABox) {
  Rng rng(7);
  for (int trial = 0; trial < 300; ++trial) {
    Triangle t{RandomPoint(rng), RandomPoint(rng), RandomPoint(rng)};
    Aabb clip = RandomBox(rng, t);
    ExpectClippedBox(t, clip, ClipTriangleToBox(t.p0, t.p1, t.p2, clip), "clip", trial);
    if (HasFailure()) return;
  }
}

TEST(Clip, TriangleWithinTheBoxKeepsItsOwnBox) {
  Triangle t{Vec3(0.1f, 0.2f, 0.3f), Vec3(0.7f, 0.25f, 0.35f), Vec3(0.4f, 0.9f, 0.6f)};
  Aabb own(t.p0, t.p0);
  own.Grow(t.p1);
  own.Grow(t.p2);
  Aabb got = ClipTriangleToBox(t.p0, t.p1, t.p2, Aabb(Vec3(0.0f), Vec3(1.0f)));
  for (int a = 0; a < 3; ++a) {
    EXPECT_LE(got.lo[a], own.lo[a]);
    EXPECT_GE(got.hi[a], own.hi[a]);
    EXPECT_NEAR(got.lo[a], own.lo[a], 1e-6f);
    EXPECT_NEAR(got.hi[a], own.hi[a], 1e-6f);
  }
  // A box the triangle misses: nothing is left
  EXPECT_TRUE(ClipTriangleToBox(t.p0, t.p1, t.p2, Aabb(Vec3(2.0f), Vec3(3.0f))).Empty());
}

TEST(Clip, SplitGivesEachSideTheBoxOfItsPart) {
  Rng rng(11);
  for (int trial = 0; trial < 300; ++trial) {
    Triangle t{RandomPoint(rng), RandomPoint(rng), RandomPoint(rng)};
    Aabb clip = RandomBox(rng, t);
    int axis = int(rng.NextU32() % 3);
    float lo = std::max(clip.lo[axis], std::min({t.p0[axis], t.p1[axis], t.p2[axis]}));
    float hi = std::min(clip.hi[axis], std::max({t.p0[axis], t.p1[axis], t.p2[axis]}));
    if (!(lo < hi)) continue;
    float split = rng.Uniform() < 0.2f ? t.p0[axis] : lo + (hi - lo) * rng.Uniform();
    if (!(split > clip.lo[axis] && split < clip.hi[axis])) continue;
    Aabb below, above;
    SplitClippedTriangle(t.p0, t.p1, t.p2, clip, axis, split, &below, &above);
    Aabb cell_below = clip, cell_above = clip;
    cell_below.hi[axis] = split;
    cell_above.lo[axis] = split;
    ExpectClippedBox(t, cell_below, below, "below", trial);
    ExpectClippedBox(t, cell_above, above, "above", trial);
    if (HasFailure()) return;
  }
}

}  // namespace
}  // namespace sheer
