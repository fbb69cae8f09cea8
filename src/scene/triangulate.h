// Polygon triangulation by ear clipping in the polygon's plane (concave polygons included).
#pragma once

#include <cstdint>
#include <vector>

#include "base/math.h"

namespace sheer {

// Appends triangles (three corner indices into p each) covering the simple polygon p[0..n) to
// tris, wound like the polygon. Zero-area ears (collinear corners) are left out, so a polygon
// with no area gives no triangles. Returns the number of triangles appended.
int TriangulatePolygon(const Vec3* p, int n, std::vector<uint32_t>* tris);

// The polygon's normal by Newell's method, scaled to twice its area.
Vec3 PolygonNormal(const Vec3* p, int n);

}  // namespace sheer
