// The scene as plain arrays: static room triangles, materials, lights, camera, and the curtain,
// wind and animation settings read from a scene file (DESIGN.md section 7).
#pragma once

#include <string>
#include <vector>

#include "base/math.h"
#include "bsdf/material.h"

namespace sheer {

// World-space triangles, structure of arrays. Vertex normals are shading normals (the
// geometric normal where a file gives none).
struct Triangles {
  std::vector<Vec3> p0, p1, p2;
  std::vector<Vec3> n0, n1, n2;
  std::vector<uint32_t> material;  // index into Scene::materials

  size_t size() const { return p0.size(); }
  void clear();
  void reserve(size_t n);
  void push_back(Vec3 a, Vec3 b, Vec3 c, Vec3 na, Vec3 nb, Vec3 nc, uint32_t mat);
  void append(const Triangles& other);
};

struct Camera {
  Vec3 position = Vec3(0, 1.5f, 4);
  Vec3 target = Vec3(0, 1.5f, 0);
  Vec3 up = Vec3(0, 1, 0);
  float fov_y = 50.0f;  // vertical field of view, degrees, in (0, 180)
};

struct PointLight {
  Vec3 position;
  Vec3 intensity = Vec3(10.0f);  // radiant intensity (W/sr) per channel
};

// The curtain: a rectangular particle grid hung from a rod along +x at the top edge,
// hanging toward -y, facing +z (DESIGN.md section 6).
struct CurtainDesc {
  bool enabled = false;
  int columns = 100;                   // particles along the rod
  int rows = 64;                       // particles down the curtain
  float width = 2.0f;                  // metres along the rod
  float height = 2.2f;                 // metres hanging
  Vec3 rod_start = Vec3(-1, 2.4f, 0);  // left end of the rod (top-left corner of the cloth)
  uint32_t material = 0;               // index into Scene::materials
  float mass = 0.1f;                   // kg per square metre
  float stretch_compliance = 1e-8f;    // XPBD compliance of distance constraints (m/N)
  float bend_compliance = 1e-4f;       // XPBD compliance of bending constraints
  float damping = 0.02f;               // velocity damping per second
  int substeps = 20;                   // per 1/60 s step
  bool sliding_rings = false;
  bool tethers = true;
  float wall_gap = 0.05f;         // metres from the rod back to the window wall plane z = rod_start.z - wall_gap
  float drag_coefficient = 0.5f;  // aerodynamic drag of a cloth triangle (porous voile: below a plate's 1)
  float lift_coefficient = 0.3f;  // aerodynamic lift of a cloth triangle
};

// A solid the curtain collides with (furniture): an axis-aligned box [lo, hi] or a sphere.
struct Collider {
  enum Type { kBox, kSphere } type = kBox;
  Vec3 lo, hi;
  Vec3 center;
  float radius = 0;
};

struct WindDesc {
  Vec3 direction = Vec3(0, 0, 1);  // blowing into the room (perpendicular to the window)
  float speed = 1.5f;              // m/s
  float gust_strength = 0.5f;      // relative amplitude of the smooth gust noise
  float gust_period = 2.0f;        // seconds
};

struct AnimationDesc {
  float fps = 30.0f;
  int frames = 150;
};

struct RenderSettings {
  int width = 320;
  int height = 320;
  int trace_depth = 4;
};

struct Scene {
  std::string source;  // file the scene came from
  std::vector<Material> materials;
  std::vector<std::string> material_names;
  Triangles triangles;  // the static room
  std::vector<PointLight> lights;
  Vec3 ambient = Vec3(0.05f);  // ambient radiance (L_ambient of the Whitted model)
  Camera camera;
  CurtainDesc curtain;
  std::vector<Collider> colliders;
  WindDesc wind;
  AnimationDesc animation;
  RenderSettings render;

  // Index of the named material, adding a default one where missing.
  uint32_t MaterialIndex(const std::string& name);
  Aabb Bounds() const;
};

}  // namespace sheer
