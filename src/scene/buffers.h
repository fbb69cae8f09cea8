// The world-space triangle array on a backend (scene.refresh in the frame loop) and the plain
// view of it that kernels read.
#pragma once

#include <thrust/copy.h>
#include <vector>

#include "base/parallel.h"
#include "scene/scene.h"

namespace sheer {

// What kernels see of the triangles: raw pointers, valid on the backend that owns them.
struct TriangleView {
  const Vec3* p0 = nullptr;
  const Vec3* p1 = nullptr;
  const Vec3* p2 = nullptr;
  const Vec3* n0 = nullptr;
  const Vec3* n1 = nullptr;
  const Vec3* n2 = nullptr;
  const uint32_t* material = nullptr;
  uint32_t count = 0;

  SHEER_CPU_GPU Aabb Bounds(uint32_t i) const {
    Aabb b;
    b.Grow(p0[i]);
    b.Grow(p1[i]);
    b.Grow(p2[i]);
    return b;
  }
};

// Copies a host array into a backend vector (an empty source just empties it).
template <class T, class V>
void CopyIn(const std::vector<T>& source, V* target) {
  target->resize(source.size());
  if (!source.empty()) thrust::copy(source.begin(), source.end(), target->begin());
}

template <class B>
struct TriangleBuffers {
  template <class T>
  using Vector = typename B::template Vector<T>;
  Vector<Vec3> p0, p1, p2, n0, n1, n2;
  Vector<uint32_t> material;

  size_t size() const { return p0.size(); }

  // Copies host triangles in (the vectors keep their capacity between frames).
  void Upload(const Triangles& t) {
    CopyIn(t.p0, &p0);
    CopyIn(t.p1, &p1);
    CopyIn(t.p2, &p2);
    CopyIn(t.n0, &n0);
    CopyIn(t.n1, &n1);
    CopyIn(t.n2, &n2);
    CopyIn(t.material, &material);
  }

  TriangleView View() const {
    TriangleView v;
    v.p0 = Data(p0);
    v.p1 = Data(p1);
    v.p2 = Data(p2);
    v.n0 = Data(n0);
    v.n1 = Data(n1);
    v.n2 = Data(n2);
    v.material = Data(material);
    v.count = uint32_t(p0.size());
    return v;
  }
};

}  // namespace sheer
