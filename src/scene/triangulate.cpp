#include "scene/triangulate.h"

#include <cmath>

namespace sheer {

namespace {

struct Point2 {
  double x, y;
};

// Twice the signed area of the 2D triangle abc (positive when counter-clockwise).
double Orient(Point2 a, Point2 b, Point2 c) { return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x); }

bool SamePoint(Point2 a, Point2 b) { return a.x == b.x && a.y == b.y; }

// Whether p lies inside or on the counter-clockwise triangle abc.
bool InTriangle(Point2 p, Point2 a, Point2 b, Point2 c) {
  return Orient(a, b, p) >= 0 && Orient(b, c, p) >= 0 && Orient(c, a, p) >= 0;
}

}  // namespace

Vec3 PolygonNormal(const Vec3* p, int n) {
  Vec3 normal(0.0f);
  for (int i = 0; i < n; ++i) {
    Vec3 a = p[i], b = p[(i + 1) % n];
    normal += Vec3((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
  }
  return normal;
}

int TriangulatePolygon(const Vec3* p, int n, std::vector<uint32_t>* tris) {
  if (n < 3) return 0;
  Aabb box;
  for (int i = 0; i < n; ++i) box.Grow(p[i]);
  double size = MaxComponent(box.Extent());
  double magnitude = std::fmax(MaxComponent(Abs(box.lo)), MaxComponent(Abs(box.hi)));
  if (!(size > 0) || !std::isfinite(size) || !std::isfinite(magnitude)) return 0;
  // Twice the area below which an ear is float rounding of its corners, not a triangle
  double eps = std::fmax(1e-9 * size * size, 8 * 1.1920929e-7 * magnitude * size);

  if (n == 3) {
    if (!(Length(Cross(p[1] - p[0], p[2] - p[0])) > eps)) return 0;
    tris->insert(tris->end(), {0u, 1u, 2u});
    return 1;
  }

  // Project onto the polygon's plane, counter-clockwise seen from its normal
  Vec3 normal = PolygonNormal(p, n);
  if (!(Length(normal) > eps)) return 0;
  Frame frame = Frame::FromZ(Normalize(normal));
  std::vector<Point2> q(n);
  double area = 0;
  for (int i = 0; i < n; ++i) q[i] = {double(Dot(p[i], frame.s)), double(Dot(p[i], frame.t))};
  for (int i = 0; i < n; ++i) area += q[i].x * q[(i + 1) % n].y - q[(i + 1) % n].x * q[i].y;
  if (area < 0)
    for (Point2& v : q) v.y = -v.y;

  // Ear clipping over a ring of the remaining corners
  std::vector<int> next(n), prev(n);
  for (int i = 0; i < n; ++i) {
    next[i] = (i + 1) % n;
    prev[i] = (i + n - 1) % n;
  }
  auto remove = [&](int i) {
    next[prev[i]] = next[i];
    prev[next[i]] = prev[i];
  };
  int emitted = 0;
  int remaining = n;
  int corner = 0;
  while (remaining > 3) {
    int best = -1;
    double best_turn = 0;
    bool clipped = false;
    for (int k = 0, i = corner; k < remaining; ++k, i = next[i]) {
      int a = prev[i], c = next[i];
      double turn = Orient(q[a], q[i], q[c]);
      // A corner on a straight line (or a zero-width spike) adds no area
      if (std::fabs(turn) <= eps) {
        remove(i);
        --remaining;
        corner = c;
        clipped = true;
        break;
      }
      if (turn <= 0) continue;
      if (turn > best_turn) {
        best_turn = turn;
        best = i;
      }
      bool ear = true;
      for (int j = next[c]; j != a && ear; j = next[j]) {
        if (SamePoint(q[j], q[a]) || SamePoint(q[j], q[i]) || SamePoint(q[j], q[c])) continue;
        if (InTriangle(q[j], q[a], q[i], q[c])) ear = false;
      }
      if (ear) {
        tris->insert(tris->end(), {uint32_t(a), uint32_t(i), uint32_t(c)});
        ++emitted;
        remove(i);
        --remaining;
        corner = c;
        clipped = true;
        break;
      }
    }
    if (clipped) continue;
    // No ear: the polygon intersects itself; clip its most convex corner anyway
    if (best < 0) return emitted;
    tris->insert(tris->end(), {uint32_t(prev[best]), uint32_t(best), uint32_t(next[best])});
    ++emitted;
    corner = next[best];
    remove(best);
    --remaining;
  }
  int a = prev[corner], c = next[corner];
  if (Orient(q[a], q[corner], q[c]) > eps) {
    tris->insert(tris->end(), {uint32_t(a), uint32_t(corner), uint32_t(c)});
    ++emitted;
  }
  return emitted;
}

}  // namespace sheer
