// The frame loop (DESIGN.md section 1): cloth.step -> scene.refresh -> kdtree.build -> tracer.render.
#pragma once

#include "cloth/cloth.h"
#include "kdtree/kdtree.h"
#include "render/renderer.h"
#include "render/tracer.h"

namespace sheer {

template <class B>
class FrameLoop {
 public:
  // Uploads the static room once, sets up the curtain and builds the first tree.
  void Init(const Scene& scene, const RenderSettings& settings);
  // Advances the cloth by dt seconds, writes its triangles after the room's and rebuilds the tree.
  void Step(float dt);
  void Render(const Camera& camera, Image* out);

  TracerSettings settings;
  FrameTimings timings;

  const TriangleBuffers<B>& Triangles() const { return tris_; }
  const KdTree<B>& Tree() const { return tree_; }
  bool HasCurtain() const { return has_curtain_; }
  ClothSimulation<B>& Cloth() { return cloth_; }
  Tracer<B>& FrameTracer() { return tracer_; }
  const Tracer<B>& FrameTracer() const { return tracer_; }

 private:
  void Refresh();
  void Build();

  bool has_curtain_ = false;
  uint32_t curtain_material_ = 0;
  size_t static_count_ = 0;
  ClothSimulation<B> cloth_;
  TriangleBuffers<B> tris_;
  ZhouBuilder<B> builder_;
  KdTree<B> tree_;
  Tracer<B> tracer_;
};

}  // namespace sheer
