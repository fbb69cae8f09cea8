// The frame loop's template members and the renderer of each backend; render.cpp and render.cu
// instantiate them.
#pragma once

#include <thrust/copy.h>

#include <chrono>

#include "base/error.h"
#include "render/frame_loop.h"
#include "render/tracer_impl.h"

namespace sheer {

namespace frame_loop_detail {
using Clock = std::chrono::steady_clock;
inline double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}
}  // namespace frame_loop_detail

template <class B>
void FrameLoop<B>::Init(const Scene& scene, const RenderSettings& render) {
  settings.width = render.width;
  settings.height = render.height;
  settings.trace_depth = render.trace_depth;
  tracer_.SetScene(scene);
  builder_.shape_statistics = false;

  // The world triangle array: the static room, then room for the curtain
  ::sheer::Triangles world = scene.triangles;
  static_count_ = world.size();
  has_curtain_ = scene.curtain.enabled;
  if (has_curtain_) {
    cloth_.Init(scene);
    curtain_material_ = scene.curtain.material;
    world.reserve(static_count_ + cloth_.TriangleCount());
    for (uint32_t i = 0; i < cloth_.TriangleCount(); ++i)
      world.push_back(Vec3(0.0f), Vec3(0.0f), Vec3(0.0f), Vec3(0, 0, 1), Vec3(0, 0, 1), Vec3(0, 0, 1),
                      curtain_material_);
  }
  tris_.Upload(world);
  if (has_curtain_) Refresh();
  auto t0 = frame_loop_detail::Clock::now();
  Build();
  timings.build_ms = frame_loop_detail::Ms(t0, frame_loop_detail::Clock::now());
}

template <class B>
void FrameLoop<B>::Refresh() {
  cloth_.WriteTriangles(&tris_, static_count_, curtain_material_);
}

template <class B>
void FrameLoop<B>::Build() {
  builder_.Build(tris_.View(), &tree_);
  timings.kd_nodes = uint32_t(tree_.nodes.size());
}

template <class B>
void FrameLoop<B>::Step(float dt) {
  using namespace frame_loop_detail;
  // A static scene keeps the tree built by Init (and its build time)
  if (!has_curtain_) {
    timings.cloth_ms = timings.refresh_ms = 0;
    return;
  }
  auto t0 = Clock::now();
  cloth_.Step(dt);
  auto t1 = Clock::now();
  Refresh();
  auto t2 = Clock::now();
  Build();
  auto t3 = Clock::now();
  timings.cloth_ms = Ms(t0, t1);
  timings.refresh_ms = Ms(t1, t2);
  timings.build_ms = Ms(t2, t3);
}

template <class B>
void FrameLoop<B>::Render(const Camera& camera, Image* out) {
  tracer_.Render(tree_.View(), tris_.View(), camera, settings, out);
  timings.trace_ms = tracer_.timings.trace_ms;
  timings.shade_ms = tracer_.timings.shade_ms;
  timings.resolve_ms = tracer_.timings.resolve_ms;
  timings.rays = tracer_.timings.rays;
  timings.nonfinite_pixels = tracer_.timings.nonfinite_pixels;
}

// The Renderer of one backend: the frame loop behind the host interface. It keeps the scene's
// materials, lights and ambient light (not its triangles) for material edits.
template <class B>
class RendererOn final : public Renderer {
 public:
  explicit RendererOn(const Scene& scene) {
    loop_.Init(scene, scene.render);
    shading_.materials = scene.materials;
    shading_.lights = scene.lights;
    shading_.ambient = scene.ambient;
  }
  BackendKind Backend() const override { return B::kKind; }
  void Step(float dt) override { loop_.Step(dt); }
  void Render(const Camera& camera, Image* out) override { loop_.Render(camera, out); }
  FrameTimings Timings() const override { return loop_.timings; }
  void SetResolution(int width, int height) override {
    loop_.settings.width = width;
    loop_.settings.height = height;
  }
  void SetTraceDepth(int depth) override { loop_.settings.trace_depth = depth; }
  void SetExposure(float exposure) override { loop_.settings.exposure = exposure; }
  void SetTilePixels(uint32_t pixels) override { loop_.settings.tile_pixels = pixels; }
  void SetWindSpeed(float speed) override {
    if (loop_.HasCurtain()) loop_.Cloth().SetWindSpeed(speed);
  }
  void SetMaterial(uint32_t index, const Material& material) override {
    if (index >= shading_.materials.size()) throw Error("material " + std::to_string(index) + " does not exist");
    shading_.materials[index] = material;
    loop_.FrameTracer().SetScene(shading_);
  }
  uint32_t TriangleCount() const override { return uint32_t(loop_.Triangles().size()); }
  Triangles CopyTriangles() const override {
    const TriangleBuffers<B>& t = loop_.Triangles();
    Triangles out;
    size_t n = t.size();
    for (auto* v : {&out.p0, &out.p1, &out.p2, &out.n0, &out.n1, &out.n2}) v->resize(n);
    out.material.resize(n);
    thrust::copy(t.p0.begin(), t.p0.end(), out.p0.begin());
    thrust::copy(t.p1.begin(), t.p1.end(), out.p1.begin());
    thrust::copy(t.p2.begin(), t.p2.end(), out.p2.begin());
    thrust::copy(t.n0.begin(), t.n0.end(), out.n0.begin());
    thrust::copy(t.n1.begin(), t.n1.end(), out.n1.begin());
    thrust::copy(t.n2.begin(), t.n2.end(), out.n2.begin());
    thrust::copy(t.material.begin(), t.material.end(), out.material.begin());
    return out;
  }
  void CopyTree(std::vector<KdNode>* nodes, Aabb* bounds) const override {
    const KdTree<B>& tree = loop_.Tree();
    nodes->resize(tree.nodes.size());
    thrust::copy(tree.nodes.begin(), tree.nodes.end(), nodes->begin());
    *bounds = tree.bounds;
  }
  std::vector<RayBatch> CapturedRays() const override { return loop_.FrameTracer().CapturedRays(); }
  double TraceBatch(const RayBatch& rays, HitDistances* t) override {
    return loop_.FrameTracer().TraceBatch(loop_.Tree().View(), loop_.Triangles().View(), rays, t);
  }

 private:
  FrameLoop<B> loop_;
  Scene shading_;
};

}  // namespace sheer
