// The frame loop behind a backend-erased host interface, so app/ and the viewer choose the CPU or
// CUDA backend at run time. Virtual calls stay here, on the host, never in kernels.
#pragma once

#include <memory>
#include <vector>

#include "base/image.h"
#include "base/parallel.h"
#include "render/tracer.h"
#include "scene/scene.h"

namespace sheer {

// Milliseconds per stage of the last Step and Render.
struct FrameTimings {
  double cloth_ms = 0;    // cloth.step
  double refresh_ms = 0;  // scene.refresh: the curtain's triangles written after the room's
  double build_ms = 0;    // kdtree.build
  double trace_ms = 0;    // camera and secondary rays, every level
  double shade_ms = 0;    // lights, shadow rays, ambient
  double resolve_ms = 0;  // levels summed into pixels, exposure, copy out
  uint64_t rays = 0;      // rays traced in the last Render (camera and secondary)
  uint32_t kd_nodes = 0;  // nodes of the current kd-tree
  uint32_t nonfinite_pixels = 0;
};

class Renderer {
 public:
  virtual ~Renderer() = default;
  virtual BackendKind Backend() const = 0;
  // One frame of simulation: cloth.step -> scene.refresh -> kdtree.build.
  virtual void Step(float dt) = 0;
  virtual void Render(const Camera& camera, Image* out) = 0;
  virtual FrameTimings Timings() const = 0;
  // Image size, trace depth and exposure of the following renders.
  virtual void SetResolution(int width, int height) = 0;
  virtual void SetTraceDepth(int depth) = 0;
  virtual void SetExposure(float exposure) = 0;
  // Pixels traced together (the queues' memory); the image does not depend on it.
  virtual void SetTilePixels(uint32_t pixels) = 0;
  // Live edits that reach the next Step or Render without restarting the cloth: the mean wind
  // speed (m/s; nothing without a curtain) and one of the scene's materials.
  virtual void SetWindSpeed(float speed) = 0;
  virtual void SetMaterial(uint32_t index, const Material& material) = 0;
  virtual uint32_t TriangleCount() const = 0;
  // Host copies of the current world triangles (room and curtain) and kd-tree, for views and tools.
  virtual Triangles CopyTriangles() const = 0;
  virtual void CopyTree(std::vector<KdNode>* nodes, Aabb* bounds) const = 0;
  // Every trace level of the last Render's last tile, for tracing them again elsewhere.
  virtual std::vector<RayBatch> CapturedRays() const = 0;
  // Closest hits of a batch through the current kd-tree; returns the milliseconds of the trace.
  virtual double TraceBatch(const RayBatch& rays, HitDistances* t) = 0;
};

// A renderer of the scene on the given backend, with the scene's render settings.
std::unique_ptr<Renderer> MakeRenderer(BackendKind backend, const Scene& scene);
// The CUDA factory (render.cu); only present where the CUDA backend is built.
std::unique_ptr<Renderer> MakeCudaRenderer(const Scene& scene);

}  // namespace sheer
