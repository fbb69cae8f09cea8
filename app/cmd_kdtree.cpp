// sheer kdtree [SCENE]: builds the kd-tree of a scene with the Zhou builder and the reference SAH
// builder, prints their statistics side by side, and validates closest hits against brute force.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "app/commands.h"
#include "app/scene_path.h"
#include "base/error.h"
#include "base/parallel.h"
#include "base/rng.h"
#include "cloth/cloth.h"
#include "kdtree/kdtree.h"
#include "kdtree/synthetic.h"
#include "kdtree/traverse.h"
#include "scene/buffers.h"
#include "scene/load.h"

namespace sheer {

namespace {

struct KdtreeOptions {
  GlobalOptions global;
  std::string scene;
  std::string synthetic;
  int repeat = 1;
  int validate = 0;
  double time = 1.0;
  bool perfect_splits = false;
  bool json = false;
};

struct Validation {
  int rays = 0;
  int hits = 0;
  int mismatches = 0;
  double nodes_per_ray = 0, triangles_per_ray = 0;
};

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// A synthetic scene (kdtree/synthetic.h) seen by a camera outside its bounds, looking at its center.
Scene SyntheticSceneWithCamera(const std::string& name) {
  Scene scene;
  scene.triangles = SyntheticScene(name);
  Aabb b;
  for (size_t i = 0; i < scene.triangles.size(); ++i) {
    b.Grow(scene.triangles.p0[i]);
    b.Grow(scene.triangles.p1[i]);
    b.Grow(scene.triangles.p2[i]);
  }
  Vec3 center = (b.lo + b.hi) * 0.5f;
  scene.camera.target = center;
  scene.camera.position = center + Normalize(Vec3(0.3f, 0.4f, 1.0f)) * (1.5f * Length(b.Extent()));
  return scene;
}

// The scene's world triangles: the static room, then the curtain after `time` simulated seconds.
Triangles WorldTriangles(const Scene& scene, double time) {
  Triangles t = scene.triangles;
  if (!scene.curtain.enabled) return t;
  ClothSimulation<CpuBackend> cloth;
  cloth.Init(scene);
  cloth.Step(float(time));
  TriangleBuffers<CpuBackend> buffers;
  buffers.Upload(t);
  size_t room = t.size(), total = room + cloth.TriangleCount();
  for (auto* v : {&buffers.p0, &buffers.p1, &buffers.p2, &buffers.n0, &buffers.n1, &buffers.n2}) v->resize(total);
  buffers.material.resize(total);
  cloth.WriteTriangles(&buffers, room, scene.curtain.material);
  Triangles out;
  out.p0.assign(buffers.p0.begin(), buffers.p0.end());
  out.p1.assign(buffers.p1.begin(), buffers.p1.end());
  out.p2.assign(buffers.p2.begin(), buffers.p2.end());
  out.n0.assign(buffers.n0.begin(), buffers.n0.end());
  out.n1.assign(buffers.n1.begin(), buffers.n1.end());
  out.n2.assign(buffers.n2.begin(), buffers.n2.end());
  out.material.assign(buffers.material.begin(), buffers.material.end());
  return out;
}

// Validation rays: random rays through the bounds, camera rays, and rays aimed exactly at
// vertices and edge midpoints (shared edges).
std::vector<Ray> ValidationRays(const Scene& scene, const Triangles& t, int count) {
  std::vector<Ray> rays;
  if (t.size() == 0) return rays;
  Rng rng(2008);
  Aabb b;
  for (size_t i = 0; i < t.size(); ++i) {
    b.Grow(t.p0[i]);
    b.Grow(t.p1[i]);
    b.Grow(t.p2[i]);
  }
  auto in = [&](const Aabb& box) {
    return Vec3(box.lo.x + rng.Uniform() * (box.hi.x - box.lo.x), box.lo.y + rng.Uniform() * (box.hi.y - box.lo.y),
                box.lo.z + rng.Uniform() * (box.hi.z - box.lo.z));
  };
  const Camera& cam = scene.camera;
  Vec3 forward = Normalize(cam.target - cam.position);
  Vec3 right = Normalize(Cross(forward, cam.up));
  Vec3 up = Cross(right, forward);
  float tan_half = std::tan(cam.fov_y * kPi / 360.0f);
  float aspect = float(scene.render.width) / float(std::max(1, scene.render.height));
  for (int i = 0; i < count; ++i) {
    Vec3 o, target;
    switch (i % 3) {
      case 0:
        o = in(b);
        target = in(b);
        break;
      case 1: {
        float x = (2 * rng.Uniform() - 1) * tan_half * aspect, y = (2 * rng.Uniform() - 1) * tan_half;
        o = cam.position;
        target = cam.position + forward + right * x + up * y;
        break;
      }
      default: {
        size_t k = rng.NextU32() % t.size();
        uint32_t which = rng.NextU32() % 3;
        target = which == 0 ? t.p0[k] : which == 1 ? (t.p0[k] + t.p1[k]) * 0.5f : t.p2[k];
        o = rng.Uniform() < 0.5f ? cam.position : in(b);
        break;
      }
    }
    Vec3 d = target - o;
    if (LengthSquared(d) == 0) d = Vec3(0, 0, 1);
    rays.push_back({o, d});
  }
  return rays;
}

// Brute-force closest hits (the same watertight test against every triangle), computed once for
// every tree that is validated.
std::vector<Hit> BruteForceHits(const TriangleView& tris, const std::vector<Ray>& rays) {
  std::vector<Hit> hits(rays.size());
  const Ray* r = rays.data();
  Hit* h = hits.data();
  ParallelFor<CpuBackend>("kdtree.validate.brute", int64_t(rays.size()),
                          [=](int64_t i) { IntersectBruteForce(tris, r[i], 0, kInfinity, &h[i]); });
  return hits;
}

// Closest hits through the tree against brute force. A mismatch is a hit/miss disagreement or a
// different triangle at a different t.
Validation Validate(const KdTreeView& tree, const TriangleView& tris, const std::vector<Ray>& rays,
                    const std::vector<Hit>& brute) {
  size_t n = rays.size();
  std::vector<uint32_t> hit(n), bad(n), nodes(n), triangles(n);
  const Ray* r = rays.data();
  const Hit* brute_p = brute.data();
  uint32_t *hit_p = hit.data(), *bad_p = bad.data(), *nodes_p = nodes.data(), *tri_p = triangles.data();
  ParallelFor<CpuBackend>("kdtree.validate", int64_t(n), [=](int64_t i) {
    Hit a, b = brute_p[i];
    TraversalCounters counters;
    bool ha = IntersectClosest(tree, tris, r[i], 0, kInfinity, &a, &counters);
    bool hb = b.tri != kNoTriangle;
    hit_p[i] = hb;
    bad_p[i] = !(ha == hb && (!ha || a.tri == b.tri || a.t == b.t));
    nodes_p[i] = counters.nodes;
    tri_p[i] = counters.triangles;
  });
  Validation v;
  v.rays = int(n);
  for (size_t i = 0; i < n; ++i) {
    v.hits += int(hit[i]);
    v.mismatches += int(bad[i]);
    v.nodes_per_ray += nodes[i];
    v.triangles_per_ray += triangles[i];
  }
  if (n) {
    v.nodes_per_ray /= double(n);
    v.triangles_per_ray /= double(n);
  }
  return v;
}

nlohmann::json StatsJson(const KdBuildStats& s, double build_ms, const Validation* v) {
  nlohmann::json j = {{"build_ms", build_ms},  {"nodes", s.nodes},           {"leaves", s.leaves},
                      {"depth", s.depth},      {"references", s.references}, {"refs_per_triangle", s.refs_per_triangle},
                      {"sah_cost", s.sah_cost}};
  if (v) {
    j["rays"] = v->rays;
    j["mismatches"] = v->mismatches;
    j["nodes_per_ray"] = v->nodes_per_ray;
    j["triangles_per_ray"] = v->triangles_per_ray;
    j["traversal_cost_per_ray"] = v->nodes_per_ray + v->triangles_per_ray;
  }
  return j;
}

int Run(const KdtreeOptions& o) {
  ApplyGlobalOptions(o.global);
  BackendKind backend = ChooseBackend(o.global.backend.c_str());
  std::string path;
  Scene scene;
  if (!o.synthetic.empty()) {
    path = "synthetic:" + o.synthetic;
    scene = SyntheticSceneWithCamera(o.synthetic);
  } else {
    path = o.scene.empty() ? DefaultScenePath() : o.scene;
    scene = LoadScene(path);
  }
  Triangles world = WorldTriangles(scene, o.time);
  TriangleBuffers<CpuBackend> buffers;
  buffers.Upload(world);
  TriangleView view = buffers.View();

  // Zhou builder, repeated for a median time (the builder keeps its buffers between builds)
  KdTree<CpuBackend> zhou;
  std::vector<double> zhou_ms;
  std::vector<KdBuildStats> zhou_stats;
  if (backend == BackendKind::kCuda) {
    BuildZhouOnCuda(world, o.repeat, o.perfect_splits, &zhou, &zhou_ms);
  } else {
    ZhouBuilder<CpuBackend> builder;
    builder.perfect_splits = o.perfect_splits;
    for (int i = 0; i < o.repeat; ++i) {
      builder.Build(view, &zhou);
      zhou_ms.push_back(zhou.stats.total_ms);
      zhou_stats.push_back(zhou.stats);
    }
  }
  KdTree<CpuBackend> reference;
  BuildReferenceKdTree(view, &reference);

  Validation zv, rv;
  if (o.validate > 0) {
    std::vector<Ray> rays = ValidationRays(scene, world, o.validate);
    std::vector<Hit> brute = BruteForceHits(view, rays);
    zv = Validate(zhou.View(), view, rays, brute);
    rv = Validate(reference.View(), view, rays, brute);
  }
  const Validation* zp = o.validate > 0 ? &zv : nullptr;
  const Validation* rp = o.validate > 0 ? &rv : nullptr;
  double build_ms = Median(zhou_ms);
  const KdBuildStats& z = zhou.stats;
  const KdBuildStats& r = reference.stats;

  if (o.json) {
    nlohmann::json j = StatsJson(z, build_ms, zp);
    j["scene"] = path;
    j["backend"] = BackendName(backend);
    j["threads"] = ThreadCount();
    j["repeat"] = o.repeat;
    j["perfect_splits"] = o.perfect_splits;
    j["triangles"] = world.size();
    j["stage_ms"] = {{"init", z.init_ms}, {"large", z.large_ms}, {"small", z.small_ms}, {"output", z.output_ms}};
    j["large_levels"] = z.large_levels;
    j["small_roots"] = z.small_roots;
    j["reference"] = StatsJson(r, r.total_ms, rp);
    j["reference_sah_cost"] = r.sah_cost;
    j["reference_build_ms"] = r.total_ms;
    j["sah_ratio"] = r.sah_cost > 0 ? z.sah_cost / r.sah_cost : 0.0;
    if (o.validate > 0) {
      double zc = zv.nodes_per_ray + zv.triangles_per_ray, rc = rv.nodes_per_ray + rv.triangles_per_ray;
      j["reference_mismatches"] = rv.mismatches;
      j["reference_traversal_cost_per_ray"] = rc;
      j["traversal_cost_ratio"] = rc > 0 ? zc / rc : 0.0;
    }
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("%s: %zu triangles (%zu room, %zu curtain), backend %s, %d threads\n", path.c_str(), world.size(),
                scene.triangles.size(), world.size() - scene.triangles.size(), BackendName(backend), ThreadCount());
    std::printf("%-22s %14s %14s\n", "", "zhou", "reference");
    std::printf("%-22s %14.3f %14.3f\n", "build ms (median)", build_ms, r.total_ms);
    std::printf("%-22s %14.3f\n", "  init ms", z.init_ms);
    std::printf("%-22s %14.3f\n", "  large-node ms", z.large_ms);
    std::printf("%-22s %14.3f\n", "  small-node ms", z.small_ms);
    std::printf("%-22s %14.3f\n", "  output ms", z.output_ms);
    std::printf("%-22s %14u %14u\n", "nodes", z.nodes, r.nodes);
    std::printf("%-22s %14u %14u\n", "leaves", z.leaves, r.leaves);
    std::printf("%-22s %14u %14u\n", "depth", z.depth, r.depth);
    std::printf("%-22s %14.3f %14.3f\n", "refs / triangle", z.refs_per_triangle, r.refs_per_triangle);
    std::printf("%-22s %14.3f %14.3f\n", "SAH cost", z.sah_cost, r.sah_cost);
    std::printf("%-22s %14u\n", "large-stage levels", z.large_levels);
    std::printf("%-22s %14u\n", "small roots", z.small_roots);
    if (o.validate > 0) {
      std::printf("%-22s %14d %14d\n", "rays", zv.rays, rv.rays);
      std::printf("%-22s %14d %14d\n", "mismatches", zv.mismatches, rv.mismatches);
      std::printf("%-22s %14.2f %14.2f\n", "nodes / ray", zv.nodes_per_ray, rv.nodes_per_ray);
      std::printf("%-22s %14.2f %14.2f\n", "triangles / ray", zv.triangles_per_ray, rv.triangles_per_ray);
    }
  }
  return o.validate > 0 && (zv.mismatches > 0 || rv.mismatches > 0) ? 1 : 0;
}

}  // namespace

CommandRunner AddKdtreeCommand(CLI::App& app) {
  auto* command = app.add_subcommand(
      "kdtree", "Build the kd-tree of a scene with the Zhou and reference builders, compare and validate them");
  auto options = std::make_shared<KdtreeOptions>();
  AddGlobalOptions(command, &options->global);
  auto* scene = command->add_option("scene", options->scene, "Scene JSON or OBJ model (default: scenes/default.json)");
  command
      ->add_option("--synthetic", options->synthetic,
                   "Build a synthetic scene instead: flat (a curtain in an axis plane), soup (random triangles), "
                   "coplanar (touching cubes of coplanar grids)")
      ->check(CLI::IsMember(SyntheticSceneNames()))
      ->excludes(scene);
  command->add_option("--repeat", options->repeat, "Build the Zhou tree N times and report the median time")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  command->add_option("--validate", options->validate, "Compare N rays' closest hits with brute force")
      ->check(CLI::Range(0, 100000000))
      ->capture_default_str();
  command->add_option("--time", options->time, "Simulated seconds of the curtain before the build")
      ->check(CLI::Range(0.0, 3600.0))
      ->capture_default_str();
  command->add_flag("--perfect-splits", options->perfect_splits,
                    "Zhou small-node stage with perfect splits (better SAH, slower; the frame loop builds without)");
  command->add_flag("--json", options->json, "Print the statistics as one JSON object");
  return [options]() -> int { return Run(*options); };
}

}  // namespace sheer
