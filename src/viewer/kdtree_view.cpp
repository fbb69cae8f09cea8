#include "viewer/kdtree_view.h"

#include <algorithm>

#include "base/image.h"

namespace sheer {

namespace {

void AppendLine(Vec3 a, Vec3 b, Rgba8 color, std::vector<ColorVertex>* lines) {
  lines->push_back({a, color});
  lines->push_back({b, color});
}

void AppendBoxEdges(const Aabb& box, Rgba8 color, std::vector<ColorVertex>* lines) {
  const Vec3 lo = box.lo, hi = box.hi;
  auto corner = [&](int i) { return Vec3(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z); };
  // The 12 edges join corners that differ in one coordinate bit.
  for (int i = 0; i < 8; ++i)
    for (int bit = 1; bit < 8; bit <<= 1)
      if (!(i & bit)) AppendLine(corner(i), corner(i | bit), color, lines);
}

// An octahedron of radius r around p.
void AppendMarker(Vec3 p, float r, Rgba8 color, std::vector<ColorVertex>* markers) {
  const Vec3 axes[3] = {Vec3(r, 0, 0), Vec3(0, r, 0), Vec3(0, 0, r)};
  for (int sx = -1; sx <= 1; sx += 2)
    for (int sy = -1; sy <= 1; sy += 2)
      for (int sz = -1; sz <= 1; sz += 2) {
        markers->push_back({p + axes[0] * float(sx), color});
        markers->push_back({p + axes[1] * float(sy), color});
        markers->push_back({p + axes[2] * float(sz), color});
      }
}

}  // namespace

Rgba8 DisplayColor(const Material& material) {
  Vec3 c = material.color;
  return {ToSrgb8(c.x), ToSrgb8(c.y), ToSrgb8(c.z), 255};
}

void BuildKdViewGeometry(const Triangles& triangles, const std::vector<Material>& materials,
                         const std::vector<KdNodeBox>& boxes, const KdViewFilter& filter, const PickedRay& pick,
                         const std::vector<PointLight>& lights, const Aabb& bounds, KdViewGeometry* geometry) {
  geometry->triangles.clear();
  geometry->lines.clear();
  geometry->highlight.clear();
  geometry->markers.clear();

  // Triangles in their material's diffuse colour
  std::vector<Rgba8> colors(materials.size());
  for (size_t m = 0; m < materials.size(); ++m) colors[m] = DisplayColor(materials[m]);
  geometry->triangles.reserve(3 * triangles.size());
  for (size_t i = 0; i < triangles.size(); ++i) {
    uint32_t m = triangles.material[i];
    Rgba8 color = m < colors.size() ? colors[m] : Rgba8{200, 200, 200, 255};
    geometry->triangles.push_back({triangles.p0[i], color});
    geometry->triangles.push_back({triangles.p1[i], color});
    geometry->triangles.push_back({triangles.p2[i], color});
  }

  // Node boxes, then the nodes the picked ray visits over them
  for (const KdNodeBox& b : boxes)
    if (filter.Shows(b)) AppendBoxEdges(b.box, kNodeBoxColor, &geometry->lines);
  if (pick.valid) {
    for (uint32_t i : NodesVisited(boxes, pick.ray, pick.t_hit))
      if (filter.Shows(boxes[i])) AppendBoxEdges(boxes[i].box, kVisitedColor, &geometry->highlight);
    float extent = bounds.Empty() ? 1.0f : Length(bounds.Extent());
    float t_end = std::min(pick.t_hit, Length(bounds.Center() - pick.ray.o) + extent);
    AppendLine(pick.ray.o, pick.ray.o + pick.ray.d * t_end, kPickRayColor, &geometry->highlight);
  }

  // Axes from the origin, as long as the scene is large
  float size = bounds.Empty() ? 1.0f : std::max(1e-3f, MaxComponent(bounds.Extent()));
  for (int a = 0; a < 3; ++a) {
    Vec3 tip(0.0f);
    tip[a] = 0.5f * size;
    AppendLine(Vec3(0.0f), tip, kAxesColor, &geometry->lines);
  }

  // Light markers
  for (const PointLight& light : lights) AppendMarker(light.position, 0.02f * size, kLightColor, &geometry->markers);
}

}  // namespace sheer
