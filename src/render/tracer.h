// The wavefront Whitted tracer (DESIGN.md section 5): camera rays, trace every level against the
// kd-tree, spawn reflection and transmission rays below the trace depth, shade every hit of every
// level with point lights, transmittance shadow rays and ambient light, sum the levels into pixels.
#pragma once

#include <vector>

#include "base/image.h"
#include "base/parallel.h"
#include "kdtree/traverse.h"
#include "scene/buffers.h"
#include "scene/scene.h"

namespace sheer {

struct TracerSettings {
  int width = 320;
  int height = 320;
  int trace_depth = 4;                           // levels of secondary rays below the camera rays
  float exposure = 1.0f;                         // linear scale before the sRGB clamp
  uint32_t tile_pixels = 1u << 17;               // pixels traced together (bounds the queues' memory)
  uint32_t max_tile_rays = 1u << 23;             // a tile that would hold more is traced in halves
  float min_path_weight = 1e-3f;                 // > 0; secondary rays carrying less are not spawned
  bool shadow_cache = true;                      // shadow rays test the last opaque occluder first (same image)
  Vec3 sky_zenith = Vec3(0.02f, 0.03f, 0.08f);   // background radiance straight up
  Vec3 sky_horizon = Vec3(0.10f, 0.12f, 0.18f);  // background radiance at the horizon and below
};

// Milliseconds spent in each step of the last Render.
struct TracerTimings {
  double trace_ms = 0;            // camera rays, tracing and spawning, every level
  double shade_ms = 0;            // lights, shadow rays, ambient, background
  double resolve_ms = 0;          // sum of the levels per pixel, exposure, copy out
  uint64_t rays = 0;              // camera and secondary rays traced
  uint32_t tiles = 0;             // tiles traced (more than width x height / tile_pixels: ray budget)
  uint32_t nonfinite_pixels = 0;  // pixels whose radiance was NaN or infinite (set to 0)
};

// Rays of one batch (a trace level of a frame) on the host, structure of arrays, for tracing them
// again elsewhere (sheer bench's Embree peer) and comparing.
struct RayBatch {
  std::vector<Vec3> origin, direction;
  std::vector<float> tmax;
  size_t size() const { return origin.size(); }
};

// Closest-hit distance per ray (kInfinity for a miss).
using HitDistances = std::vector<float>;

// What the tracer reads of the scene besides the triangles: materials, lights, ambient light.
struct ShadingScene {
  const Material* materials = nullptr;
  const PointLight* lights = nullptr;
  uint32_t light_count = 0;
  Vec3 ambient;
  Vec3 sky_zenith, sky_horizon;
};

template <class B>
class Tracer {
 public:
  template <class T>
  using Vector = typename B::template Vector<T>;

  // Copies the materials, lights and ambient light to the backend.
  void SetScene(const Scene& scene);
  // Renders one frame of the triangles (indexed by the tree) seen from the camera into out.
  void Render(const KdTreeView& tree, const TriangleView& tris, const Camera& camera, const TracerSettings& settings,
              Image* out);

  // Host copies of every trace level of the last tile of the last Render (the whole frame where
  // it fits one tile), one batch per level.
  std::vector<RayBatch> CapturedRays() const;
  // Closest hits of a batch of rays; returns the milliseconds of the trace alone.
  double TraceBatch(const KdTreeView& tree, const TriangleView& tris, const RayBatch& rays, HitDistances* t);

  TracerTimings timings;

 private:
  // False, with nothing written, where the tile's rays would pass settings.max_tile_rays (a tile
  // of one pixel always finishes: the weight cutoff bounds its rays).
  bool TraceTile(const KdTreeView& tree, const TriangleView& tris, const PackedLeafTriangles& leaf_tris,
                 const Camera& camera, const TracerSettings& settings, uint32_t first_pixel, uint32_t pixel_count);
  // The tree's leaf triangles: the triangles packed into packed_tris_, read through its index list.
  PackedLeafTriangles PackLeafTriangles(const KdTreeView& tree, const TriangleView& tris);
  void Grow(size_t rays);

  Vector<Material> materials_;
  Vector<PointLight> lights_;
  Vec3 ambient_;
  // The ray queue of every level of a tile, one after another, structure of arrays.
  Vector<Vec3> origin_, direction_, weight_, radiance_;
  Vector<uint32_t> pixel_;
  Vector<Hit> hit_;
  std::vector<uint32_t> level_begin_;
  // Spawn candidates (two per ray of a level), their compaction and the kept candidates' rays.
  Vector<uint32_t> spawn_flags_, spawn_offsets_, spawn_index_;
  Vector<Vec3> spawn_origin_, spawn_direction_, spawn_weight_;
  Vector<Vec3> accum_;                // linear radiance of every pixel of the frame
  Vector<LeafTriangle> packed_tris_;  // the frame's triangles as the walk reads them
  // TraceBatch's rays and hit distances.
  Vector<Vec3> batch_origin_, batch_direction_;
  Vector<float> batch_tmax_, batch_t_;
};

}  // namespace sheer
