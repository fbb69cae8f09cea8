// The kd-tree view as host geometry: the scene's triangles in their material's diffuse colour,
// every shown node box as green lines, the nodes a picked ray visits in orange over them, the ray,
// the coordinate axes in grey and each point light as a yellow marker (DESIGN.md section 8).
#pragma once

#include <cstdint>
#include <vector>

#include "base/math.h"
#include "scene/scene.h"
#include "viewer/kdtree_boxes.h"

namespace sheer {

struct Rgba8 {
  uint8_t r = 0, g = 0, b = 0, a = 255;
};
constexpr Rgba8 kNodeBoxColor = {0, 255, 0, 255};
constexpr Rgba8 kVisitedColor = {255, 128, 0, 255};
constexpr Rgba8 kPickRayColor = {0, 255, 255, 255};
constexpr Rgba8 kAxesColor = {128, 128, 128, 255};
constexpr Rgba8 kLightColor = {255, 255, 0, 255};
constexpr Rgba8 kEdgeColor = {0, 0, 0, 255};

struct ColorVertex {
  Vec3 p;
  Rgba8 color;
};

struct PickedRay {
  bool valid = false;
  Ray ray;
  float t_hit = kInfinity;  // where it stops (kInfinity: it leaves the scene)
};

struct KdViewGeometry {
  std::vector<ColorVertex> triangles;  // three per scene triangle; filled, then outlined in black
  std::vector<ColorVertex> lines;      // pairs: node boxes and axes
  std::vector<ColorVertex> highlight;  // pairs drawn over the scene: the nodes a picked ray visits, the ray
  std::vector<ColorVertex> markers;    // triangles drawn over everything: the light markers
};

// The displayed colour of a material: its diffuse colour, sRGB encoded.
Rgba8 DisplayColor(const Material& material);

// Fills `geometry` for one frame. `boxes` are the tree's node boxes (KdNodeBoxes); `bounds` the
// scene's, which sizes the axes and the light markers.
void BuildKdViewGeometry(const Triangles& triangles, const std::vector<Material>& materials,
                         const std::vector<KdNodeBox>& boxes, const KdViewFilter& filter, const PickedRay& pick,
                         const std::vector<PointLight>& lights, const Aabb& bounds, KdViewGeometry* geometry);

}  // namespace sheer
