// sheer bench: frames of the full loop (cloth, refresh, build, trace, shade, resolve), timed per
// stage, with Embree traced on the same rays and built from the same triangles as a peer.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "app/embree_peer.h"
#include "app/scene_path.h"
#include "base/error.h"
#include "render/renderer.h"
#include "scene/load.h"

namespace sheer {

namespace {

struct BenchOptions {
  GlobalOptions global;
  std::string scene;
  int width = 320;
  int height = 320;
  int depth = 4;
  int frames = 60;
  int warmup = 5;
  std::string curtain;  // COLUMNSxROWS override of the curtain grid
  std::string peer;
  bool json = false;
  bool check = false;
};

// Long-run check: resident memory may grow this much after warm-up.
constexpr double kMaxResidentGrowthMib = 8;

// Resident set size of this process, from /proc/self/statm.
double ResidentMib() {
  long pages = 0, resident = 0;
  FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return 0;
  if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
  std::fclose(f);
  return double(resident) * double(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

// Every corner of every world triangle (room and curtain) is finite.
bool TrianglesFinite(const Triangles& t) {
  for (const std::vector<Vec3>* corners : {&t.p0, &t.p1, &t.p2, &t.n0, &t.n1, &t.n2})
    for (const Vec3& p : *corners)
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return false;
  return true;
}

// Median, 10th and 90th percentile of a series.
struct Spread {
  double median = 0, p10 = 0, p90 = 0;
};

Spread Summarise(std::vector<double> v) {
  Spread s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) { return v[size_t(q * double(v.size() - 1) + 0.5)]; };
  s.median = at(0.5);
  s.p10 = at(0.1);
  s.p90 = at(0.9);
  return s;
}

void ApplyCurtainOverride(const std::string& text, Scene* scene) {
  int columns = 0, rows = 0;
  char x = 0;
  if (std::sscanf(text.c_str(), "%d%c%d", &columns, &x, &rows) != 3 || (x != 'x' && x != 'X'))
    throw Error("--curtain takes COLUMNSxROWS (for example 100x64), got '" + text + "'");
  if (columns < 2 || columns > 2048 || rows < 2 || rows > 2048)
    throw Error("--curtain: columns and rows must be in [2, 2048], got '" + text + "'");
  if (!scene->curtain.enabled) throw Error("--curtain: the scene " + scene->source + " has no curtain");
  scene->curtain.columns = columns;
  scene->curtain.rows = rows;
}

int RunBench(const BenchOptions& o) {
  ApplyGlobalOptions(o.global);
  BackendKind backend = ChooseBackend(o.global.backend.c_str());
  Scene scene = LoadScene(o.scene.empty() ? DefaultScenePath() : o.scene);
  if (!o.curtain.empty()) ApplyCurtainOverride(o.curtain, &scene);
  scene.render.width = o.width;
  scene.render.height = o.height;
  scene.render.trace_depth = o.depth;
  const bool peer = o.peer == "embree";
  if (peer && !EmbreePeer::Available())
    throw Error("--peer embree: this build has no Embree (apt-get install libembree-dev, then rebuild)");

  std::unique_ptr<Renderer> renderer = MakeRenderer(backend, scene);
  renderer->SetResolution(o.width, o.height);
  renderer->SetTraceDepth(o.depth);
  std::unique_ptr<EmbreePeer> embree;
  if (peer) {
    embree = std::make_unique<EmbreePeer>();
    // The peer traces the rays of the frame's last tile: one tile holds every ray of the frame
    renderer->SetTilePixels(uint32_t(o.width) * uint32_t(o.height));
  }

  const float dt = 1.0f / scene.animation.fps;
  Image image;
  std::vector<double> cloth, refresh, build, trace, shade, resolve, total, embree_build, embree_single, embree_packet,
      ours_trace_batches;
  for (std::vector<double>* v : {&cloth, &refresh, &build, &trace, &shade, &resolve, &total}) v->reserve(o.frames);
  uint64_t rays = 0, peer_rays = 0;
  double resident_warm = 0;
  for (int frame = 0; frame < o.warmup + o.frames; ++frame) {
    auto start = std::chrono::steady_clock::now();
    renderer->Step(dt);
    renderer->Render(scene.camera, &image);
    double frame_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    FrameTimings t = renderer->Timings();
    if (t.nonfinite_pixels > 0)
      throw Error("frame " + std::to_string(frame) + ": " + std::to_string(t.nonfinite_pixels) +
                  " pixels are not finite");
    if (o.check) {
      if (!TrianglesFinite(renderer->CopyTriangles()))
        throw Error("frame " + std::to_string(frame) + ": the cloth has non-finite positions or normals");
      int measured = frame - o.warmup + 1;
      // The baseline: after warm-up, and after the first frame's allocations at least
      if (frame == std::max(o.warmup, 1) - 1) resident_warm = ResidentMib();
      if (measured == 0 || measured == o.frames || (measured > 0 && measured % std::max(1, o.frames / 10) == 0))
        std::fprintf(stderr, "frame %d: resident %.1f MiB\n", frame + 1, ResidentMib());
    }
    if (frame < o.warmup) continue;
    cloth.push_back(t.cloth_ms);
    refresh.push_back(t.refresh_ms);
    build.push_back(t.build_ms);
    trace.push_back(t.trace_ms);
    shade.push_back(t.shade_ms);
    resolve.push_back(t.resolve_ms);
    total.push_back(frame_ms);
    rays = t.rays;
    if (peer) {
      Triangles tris = renderer->CopyTriangles();
      embree_build.push_back(embree->Build(tris.p0, tris.p1, tris.p2));
      // Every level of the frame as one batch: the triangles are packed once, as in a frame
      RayBatch frame_rays;
      for (const RayBatch& level : renderer->CapturedRays()) {
        frame_rays.origin.insert(frame_rays.origin.end(), level.origin.begin(), level.origin.end());
        frame_rays.direction.insert(frame_rays.direction.end(), level.direction.begin(), level.direction.end());
        frame_rays.tmax.insert(frame_rays.tmax.end(), level.tmax.begin(), level.tmax.end());
      }
      peer_rays = frame_rays.size();
      HitDistances theirs, mine;
      double single = embree->TraceSingle(frame_rays, &theirs);
      double packet = embree->TracePackets(frame_rays, &theirs);
      double ours = renderer->TraceBatch(frame_rays, &mine);
      embree_single.push_back(single);
      embree_packet.push_back(packet);
      ours_trace_batches.push_back(ours);
    }
  }

  if (o.check) {
    double growth = ResidentMib() - resident_warm;
    char message[128];
    std::snprintf(message, sizeof(message), "resident memory grew %.1f MiB after warm-up (limit %.0f MiB)", growth,
                  kMaxResidentGrowthMib);
    if (growth > kMaxResidentGrowthMib) throw Error(message);
  }

  struct Row {
    const char* name;
    Spread s;
  };
  std::vector<Row> rows = {{"cloth", Summarise(cloth)}, {"refresh", Summarise(refresh)},
                           {"build", Summarise(build)}, {"trace", Summarise(trace)},
                           {"shade", Summarise(shade)}, {"resolve", Summarise(resolve)},
                           {"frame", Summarise(total)}};
  const double frame_ms = rows.back().s.median;
  const double fps = frame_ms > 0 ? 1000.0 / frame_ms : 0;
  const double mrays = frame_ms > 0 ? double(rays) / (frame_ms * 1e3) : 0;
  Spread eb = Summarise(embree_build), es = Summarise(embree_single), ep = Summarise(embree_packet),
         ot = Summarise(ours_trace_batches);

  if (o.json) {
    nlohmann::json j;
    j["scene"] = scene.source;
    j["backend"] = BackendName(renderer->Backend());
    j["threads"] = ThreadCount();
    j["width"] = o.width;
    j["height"] = o.height;
    j["depth"] = o.depth;
    j["frames"] = o.frames;
    j["triangles"] = renderer->TriangleCount();
    j["rays_per_frame"] = rays;
    j["fps"] = fps;
    j["mrays_per_s"] = mrays;
    for (const Row& r : rows) {
      j["median_ms"][r.name] = r.s.median;
      j["p10_ms"][r.name] = r.s.p10;
      j["p90_ms"][r.name] = r.s.p90;
    }
    if (peer) {
      j["peer"]["name"] = "embree";
      j["peer"]["rays_per_frame"] = peer_rays;
      j["peer"]["build_ms"] = eb.median;
      j["peer"]["trace_single_ms"] = es.median;
      j["peer"]["trace_packet_ms"] = ep.median;
      j["peer"]["our_trace_same_rays_ms"] = ot.median;
      j["peer"]["build_ratio"] = eb.median > 0 ? rows[2].s.median / eb.median : 0;
      j["peer"]["trace_ratio_single"] = es.median > 0 ? ot.median / es.median : 0;
      j["peer"]["trace_ratio_packet"] = ep.median > 0 ? ot.median / ep.median : 0;
    }
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("scene %s: %u triangles, %dx%d, trace depth %d, backend %s, %d threads, %d frames (+%d warm-up)\n",
              scene.source.c_str(), renderer->TriangleCount(), o.width, o.height, o.depth,
              BackendName(renderer->Backend()), ThreadCount(), o.frames, o.warmup);
  std::printf("%-10s %10s %10s %10s\n", "stage", "median ms", "p10", "p90");
  for (const Row& r : rows) std::printf("%-10s %10.3f %10.3f %10.3f\n", r.name, r.s.median, r.s.p10, r.s.p90);
  std::printf("%.1f fps, %llu rays per frame, %.1f Mrays/s\n", fps, (unsigned long long)rays, mrays);
  if (peer) {
    std::printf("peer embree (same triangles, the same %llu rays, same threads):\n", (unsigned long long)peer_rays);
    std::printf("  build      ours %8.3f ms   embree %8.3f ms   ratio %.2f\n", rows[2].s.median, eb.median,
                eb.median > 0 ? rows[2].s.median / eb.median : 0);
    std::printf("  trace      ours %8.3f ms   embree single %8.3f ms (ratio %.2f)   packets %8.3f ms (ratio %.2f)\n",
                ot.median, es.median, es.median > 0 ? ot.median / es.median : 0, ep.median,
                ep.median > 0 ? ot.median / ep.median : 0);
  }
  return 0;
}

}  // namespace

CommandRunner AddBenchCommand(CLI::App& app) {
  auto* command = app.add_subcommand("bench", "Time frames of the full loop per stage (cloth, build, trace, shade)");
  auto o = std::make_shared<BenchOptions>();
  AddGlobalOptions(command, &o->global);
  command->add_option("scene", o->scene, "Scene JSON or OBJ model (default: scenes/default.json)");
  command->add_option("--width", o->width, "Image width")->check(CLI::Range(1, 16384))->capture_default_str();
  command->add_option("--height", o->height, "Image height")->check(CLI::Range(1, 16384))->capture_default_str();
  command->add_option("--depth", o->depth, "Trace depth")->check(CLI::Range(0, 64))->capture_default_str();
  command->add_option("--frames", o->frames, "Frames measured")->check(CLI::Range(1, 100000))->capture_default_str();
  command->add_option("--warmup", o->warmup, "Frames run before measuring")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  command->add_option("--curtain", o->curtain, "Curtain grid COLUMNSxROWS (e.g. 1000x500 for 1M triangles)");
  command->add_option("--peer", o->peer, "Trace the same rays through a peer and print the ratios")
      ->check(CLI::IsMember({"embree"}));
  command->add_flag("--json", o->json, "Print one JSON object");
  command->add_flag("--check", o->check,
                    "Long-run check: fail on non-finite cloth or pixels, or resident memory growing after warm-up");
  return [o]() { return RunBench(*o); };
}

}  // namespace sheer
