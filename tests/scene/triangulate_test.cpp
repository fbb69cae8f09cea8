// Ear clipping: the triangles cover exactly the polygon, none lies outside it, winding is kept.
#include <gtest/gtest.h>

#include <algorithm>

#include "base/rng.h"
#include "scene/triangulate.h"

namespace sheer {
namespace {

struct P2 {
  double x, y;
};

double ShoelaceArea(const std::vector<P2>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) a += p[i].x * p[(i + 1) % p.size()].y - p[(i + 1) % p.size()].x * p[i].y;
  return 0.5 * a;
}

// Even-odd point in polygon.
bool Inside(const std::vector<P2>& p, P2 q) {
  bool in = false;
  for (size_t i = 0, j = p.size() - 1; i < p.size(); j = i++)
    if ((p[i].y > q.y) != (p[j].y > q.y) && q.x < (p[j].x - p[i].x) * (q.y - p[i].y) / (p[j].y - p[i].y) + p[i].x)
      in = !in;
  return in;
}

// Checks a counter-clockwise 2D polygon, placed in 3D on a tilted plane.
void CheckCovers(const std::vector<P2>& poly, const char* name) {
  SCOPED_TRACE(name);
  Frame frame = Frame::FromZ(Normalize(Vec3(0.3f, -0.5f, 0.8f)));
  Vec3 origin(2, -1, 3);
  std::vector<Vec3> p;
  for (P2 q : poly) p.push_back(origin + frame.ToWorld(Vec3(float(q.x), float(q.y), 0)));
  std::vector<uint32_t> tris;
  int n = TriangulatePolygon(p.data(), int(p.size()), &tris);
  ASSERT_EQ(size_t(n) * 3, tris.size());
  EXPECT_LE(n, int(poly.size()) - 2) << "a simple polygon of n corners needs n - 2 triangles at most";
  EXPECT_GE(n, 1);
  double area = 0;
  for (int t = 0; t < n; ++t) {
    P2 a = poly[tris[3 * t]], b = poly[tris[3 * t + 1]], c = poly[tris[3 * t + 2]];
    double signed_area = 0.5 * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
    EXPECT_GT(signed_area, 0) << "triangle " << t << " is flipped";
    area += signed_area;
    // Sample points inside the triangle; every one lies inside the polygon
    for (double u : {0.2, 0.33, 0.6})
      for (double v : {0.1, 0.3}) {
        if (u + v >= 1) continue;
        P2 q{a.x + u * (b.x - a.x) + v * (c.x - a.x), a.y + u * (b.y - a.y) + v * (c.y - a.y)};
        EXPECT_TRUE(Inside(poly, q)) << "triangle " << t << " reaches outside at " << q.x << ", " << q.y;
      }
    Vec3 n3 = Cross(p[tris[3 * t + 1]] - p[tris[3 * t]], p[tris[3 * t + 2]] - p[tris[3 * t]]);
    EXPECT_GT(Dot(n3, frame.n), 0) << "winding differs from the polygon's";
  }
  EXPECT_NEAR(area, ShoelaceArea(poly), 1e-4 * ShoelaceArea(poly));
}

TEST(Triangulate, ConvexPolygons) {
  CheckCovers({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, "square");
  std::vector<P2> circle;
  for (int i = 0; i < 32; ++i) circle.push_back({std::cos(i * 2 * kPi / 32), std::sin(i * 2 * kPi / 32)});
  CheckCovers(circle, "32-gon");
}

TEST(Triangulate, ConcavePolygons) {
  CheckCovers({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}, "L");
  CheckCovers({{0, 0}, {4, 0}, {4, 3}, {3, 3}, {3, 1}, {2.5, 1}, {2.5, 3}, {1.5, 3}, {1.5, 1}, {1, 1}, {1, 3}, {0, 3}},
              "comb");
  std::vector<P2> star;
  for (int i = 0; i < 10; ++i) {
    double r = i % 2 ? 0.4 : 1.0;
    star.push_back({r * std::cos(i * kPi / 5), r * std::sin(i * kPi / 5)});
  }
  CheckCovers(star, "star");
  // A spiral: a fan from any corner would leave the polygon
  std::vector<P2> spiral;
  for (int i = 0; i <= 40; ++i) {
    double a = i * 0.3;
    spiral.push_back({(1 + 0.15 * a) * std::cos(a), (1 + 0.15 * a) * std::sin(a)});
  }
  for (int i = 40; i >= 0; --i) {
    double a = i * 0.3;
    spiral.push_back({(1.1 + 0.15 * a) * std::cos(a), (1.1 + 0.15 * a) * std::sin(a)});
  }
  if (ShoelaceArea(spiral) < 0) std::reverse(spiral.begin(), spiral.end());
  CheckCovers(spiral, "spiral");
}

TEST(Triangulate, ClockwisePolygonKeepsItsWinding) {
  Vec3 p[4] = {Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0), Vec3(1, 0, 0)};
  std::vector<uint32_t> tris;
  ASSERT_EQ(TriangulatePolygon(p, 4, &tris), 2);
  for (int t = 0; t < 2; ++t)
    EXPECT_LT(Cross(p[tris[3 * t + 1]] - p[tris[3 * t]], p[tris[3 * t + 2]] - p[tris[3 * t]]).z, 0);
}

TEST(Triangulate, CollinearCornersAddNoSlivers) {
  Vec3 p[6] = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0), Vec3(2, 1, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)};
  std::vector<uint32_t> tris;
  int n = TriangulatePolygon(p, 6, &tris);
  double area = 0;
  for (int t = 0; t < n; ++t) {
    double a = 0.5 * Length(Cross(p[tris[3 * t + 1]] - p[tris[3 * t]], p[tris[3 * t + 2]] - p[tris[3 * t]]));
    EXPECT_GT(a, 1e-6) << "zero-area triangle " << t;
    area += a;
  }
  EXPECT_NEAR(area, 2.0, 1e-6);
}

TEST(Triangulate, PolygonsWithoutAreaGiveNothing) {
  Vec3 line[4] = {Vec3(0, 0, 0), Vec3(1, 1, 1), Vec3(2, 2, 2), Vec3(3, 3, 3)};
  std::vector<uint32_t> tris;
  EXPECT_EQ(TriangulatePolygon(line, 4, &tris), 0);
  Vec3 point[3] = {Vec3(1, 2, 3), Vec3(1, 2, 3), Vec3(1, 2, 3)};
  EXPECT_EQ(TriangulatePolygon(point, 3, &tris), 0);
  EXPECT_TRUE(tris.empty());
}

TEST(Triangulate, SelfIntersectingPolygonTerminates) {
  // A bow tie and random corner soups: no hang, every index valid
  Vec3 bow[4] = {Vec3(0, 0, 0), Vec3(1, 1, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  std::vector<uint32_t> tris;
  TriangulatePolygon(bow, 4, &tris);
  Rng rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    int n = 3 + trial % 20;
    std::vector<Vec3> p(n);
    for (Vec3& v : p) v = Vec3(rng.Uniform(), rng.Uniform(), 0.01f * rng.Uniform());
    tris.clear();
    int made = TriangulatePolygon(p.data(), n, &tris);
    EXPECT_LE(made, n - 2);
    for (uint32_t i : tris) EXPECT_LT(i, uint32_t(n));
  }
}

}  // namespace
}  // namespace sheer
