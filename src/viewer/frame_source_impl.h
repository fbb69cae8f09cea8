// The viewer's frame source on one backend: the render stage's FrameLoop for cloth.step ->
// scene.refresh -> kdtree.build, and a tracer of the viewer's own so material edits reach the
// next frame without restarting the cloth. frame_source.cpp and frame_source.cu instantiate it.
#pragma once

#include <thrust/copy.h>

#include "render/frame_loop.h"
#include "viewer/frame_source.h"

namespace sheer {

template <class B>
class FrameSourceOn final : public FrameSource {
 public:
  explicit FrameSourceOn(const Scene& scene) : scene_(scene) {
    loop_.Init(scene, scene.render);
    tracer_.SetScene(scene);
  }

  BackendKind Backend() const override { return B::kKind; }
  void Step(float dt) override { loop_.Step(dt); }

  void Render(const Camera& camera, const RenderSettings& render, Image* out) override {
    TracerSettings settings = loop_.settings;
    settings.width = render.width;
    settings.height = render.height;
    settings.trace_depth = render.trace_depth;
    tracer_.Render(loop_.Tree().View(), loop_.Triangles().View(), camera, settings, out);
  }

  ViewerTimings Timings() const override {
    ViewerTimings t;
    t.cloth_ms = loop_.timings.cloth_ms + loop_.timings.refresh_ms;
    t.build_ms = loop_.timings.build_ms;
    t.trace_ms = tracer_.timings.trace_ms;
    t.shade_ms = tracer_.timings.shade_ms + tracer_.timings.resolve_ms;
    t.triangles = uint32_t(loop_.Triangles().size());
    t.kd_nodes = uint32_t(loop_.Tree().nodes.size());
    return t;
  }

  // The cloth takes a new wind from rest: ClothSimulation has no wind setter of its own.
  void SetWindSpeed(float speed) override {
    scene_.wind.speed = speed;
    if (loop_.HasCurtain()) loop_.Cloth().Init(scene_);
  }

  void SetMaterial(uint32_t index, const Material& material) override {
    if (index >= scene_.materials.size()) return;
    scene_.materials[index] = material;
    tracer_.SetScene(scene_);
  }

  void CopyTriangles(Triangles* out) const override {
    const TriangleBuffers<B>& t = loop_.Triangles();
    size_t n = t.size();
    for (auto* v : {&out->p0, &out->p1, &out->p2, &out->n0, &out->n1, &out->n2}) v->resize(n);
    out->material.resize(n);
    thrust::copy(t.p0.begin(), t.p0.end(), out->p0.begin());
    thrust::copy(t.p1.begin(), t.p1.end(), out->p1.begin());
    thrust::copy(t.p2.begin(), t.p2.end(), out->p2.begin());
    thrust::copy(t.n0.begin(), t.n0.end(), out->n0.begin());
    thrust::copy(t.n1.begin(), t.n1.end(), out->n1.begin());
    thrust::copy(t.n2.begin(), t.n2.end(), out->n2.begin());
    thrust::copy(t.material.begin(), t.material.end(), out->material.begin());
  }

  void CopyNodeBoxes(std::vector<KdNodeBox>* out) const override {
    const KdTree<B>& tree = loop_.Tree();
    nodes_.resize(tree.nodes.size());
    thrust::copy(tree.nodes.begin(), tree.nodes.end(), nodes_.begin());
    KdNodeBoxes(nodes_.data(), uint32_t(nodes_.size()), tree.bounds, out);
  }

 private:
  Scene scene_;
  FrameLoop<B> loop_;
  Tracer<B> tracer_;
  mutable std::vector<KdNode> nodes_;
};

}  // namespace sheer
