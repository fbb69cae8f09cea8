// Test geometry and the brute-force comparison shared by the kd-tree tests.
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "base/rng.h"
#include "kdtree/kdtree.h"
#include "kdtree/synthetic.h"
#include "kdtree/traverse.h"
#include "scene/buffers.h"

namespace sheer::test {

inline Vec3 RandomIn(Rng& rng, const Aabb& b) {
  return {b.lo.x + rng.Uniform() * (b.hi.x - b.lo.x), b.lo.y + rng.Uniform() * (b.hi.y - b.lo.y),
          b.lo.z + rng.Uniform() * (b.hi.z - b.lo.z)};
}

inline Vec3 RandomDirection(Rng& rng) {
  for (;;) {
    Vec3 d(2 * rng.Uniform() - 1, 2 * rng.Uniform() - 1, 2 * rng.Uniform() - 1);
    float l = LengthSquared(d);
    if (l > 1e-4f && l <= 1) return d / sqrtf(l);
  }
}

struct ValidationResult {
  int rays = 0, hits = 0, mismatches = 0;
  std::string first;
};

// Closest hits through the tree against brute force: a mismatch is a hit/miss disagreement or a
// different triangle at a different t (equal t on a shared edge is a tie, not a mismatch).
inline ValidationResult CompareWithBruteForce(const KdTreeView& tree, const TriangleView& tris,
                                              const std::vector<Ray>& rays) {
  ValidationResult r;
  for (const Ray& ray : rays) {
    Hit a, b;
    bool ha = IntersectClosest(tree, tris, ray, 0, kInfinity, &a);
    bool hb = IntersectBruteForce(tris, ray, 0, kInfinity, &b);
    r.rays++;
    r.hits += hb;
    bool ok = ha == hb && (!ha || a.tri == b.tri || a.t == b.t);
    if (ha && !IsFinite(a.t)) ok = false;
    if (!ok && r.mismatches++ == 0)
      r.first = "ray o=(" + std::to_string(ray.o.x) + "," + std::to_string(ray.o.y) + "," + std::to_string(ray.o.z) +
                ") d=(" + std::to_string(ray.d.x) + "," + std::to_string(ray.d.y) + "," + std::to_string(ray.d.z) +
                "): tree tri " + std::to_string(int(a.tri)) + " t " + std::to_string(a.t) + ", brute force tri " +
                std::to_string(int(b.tri)) + " t " + std::to_string(b.t);
  }
  return r;
}

// Random rays through the bounds, and rays aimed exactly at vertices and edge midpoints.
inline std::vector<Ray> TestRays(const Triangles& t, int random_rays, int aimed_rays, uint64_t seed) {
  Rng rng(seed);
  Aabb b;
  for (size_t i = 0; i < t.size(); ++i) {
    b.Grow(t.p0[i]);
    b.Grow(t.p1[i]);
    b.Grow(t.p2[i]);
  }
  Vec3 pad = Max(b.Extent() * 0.2f, Vec3(0.1f));
  Aabb outer(b.lo - pad, b.hi + pad);
  std::vector<Ray> rays;
  for (int i = 0; i < random_rays; ++i) {
    Vec3 o = RandomIn(rng, outer);
    Vec3 target = RandomIn(rng, b);
    Vec3 d = target - o;
    rays.push_back({o, LengthSquared(d) > 0 ? Normalize(d) : Vec3(0, 0, 1)});
  }
  for (int i = 0; i < aimed_rays && !t.p0.empty(); ++i) {
    size_t k = rng.NextU32() % t.size();
    Vec3 target;
    switch (rng.NextU32() % 3) {
      case 0:
        target = t.p0[k];
        break;
      case 1:
        target = (t.p0[k] + t.p1[k]) * 0.5f;
        break;
      default:
        target = t.p2[k];
        break;
    }
    Vec3 o = RandomIn(rng, outer);
    rays.push_back({o, target - o});
  }
  return rays;
}

struct TestMesh {
  Triangles host;
  TriangleBuffers<CpuBackend> buffers;
  explicit TestMesh(const Triangles& t) : host(t) { buffers.Upload(t); }
  TriangleView View() const { return buffers.View(); }
};

}  // namespace sheer::test
