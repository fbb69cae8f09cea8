// What the viewer drives and shows: the frame loop of src/render (cloth step, scene refresh,
// kd-tree rebuild, trace) behind the few calls the window needs.
#pragma once

#include <memory>
#include <vector>

#include "base/image.h"
#include "base/parallel.h"
#include "scene/scene.h"
#include "viewer/kdtree_boxes.h"

namespace sheer {

// Milliseconds of the last frame's stages.
struct ViewerTimings {
  double cloth_ms = 0;
  double build_ms = 0;
  double trace_ms = 0;
  double shade_ms = 0;
  uint32_t triangles = 0;
  uint32_t kd_nodes = 0;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual BackendKind Backend() const = 0;
  // Advances the cloth by dt seconds, refreshes the triangles and rebuilds the kd-tree.
  virtual void Step(float dt) = 0;
  // Traces the current frame at the settings' size and trace depth.
  virtual void Render(const Camera& camera, const RenderSettings& settings, Image* out) = 0;
  virtual ViewerTimings Timings() const = 0;
  // Live edits: the wind speed (m/s) and one material.
  virtual void SetWindSpeed(float speed) = 0;
  virtual void SetMaterial(uint32_t index, const Material& material) = 0;
  // The current frame's triangles and kd-tree node boxes, on the host, for the kd-tree view.
  virtual void CopyTriangles(Triangles* out) const = 0;
  virtual void CopyNodeBoxes(std::vector<KdNodeBox>* out) const = 0;
};

// The frame loop of the scene on the backend (choose it with ChooseBackend, which falls back).
std::unique_ptr<FrameSource> MakeFrameSource(BackendKind backend, const Scene& scene);
// The CUDA factory (frame_source.cu); only present where the CUDA backend is built.
std::unique_ptr<FrameSource> MakeCudaFrameSource(const Scene& scene);

}  // namespace sheer
