// kd-tree benchmarks: the Zhou builder on a folded, curtain-like grid with a few room boxes at
// 12.8k, 100k and 1M triangles, the reference SAH builder (O(N log N)) at the same sizes, and the
// walks on the 12.8k scene: camera rays and shadow rays one by one and in packets of 4, 8 and 16
// lanes.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "kdtree/kdtree.h"
#include "kdtree/packet.h"
#include "scene/buffers.h"

namespace sheer {
namespace {

void AddBox(Triangles* t, Vec3 lo, Vec3 hi) {
  Vec3 c[8];
  for (int i = 0; i < 8; ++i) c[i] = Vec3(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z);
  const int faces[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
  for (const auto& f : faces) {
    Vec3 n = Normalize(Cross(c[f[1]] - c[f[0]], c[f[2]] - c[f[0]]));
    t->push_back(c[f[0]], c[f[1]], c[f[2]], n, n, n, 0);
    t->push_back(c[f[0]], c[f[2]], c[f[3]], n, n, n, 0);
  }
}

// A folded curtain of about `triangles` triangles in a room of boxes (walls, floor, furniture).
Triangles CurtainScene(int triangles) {
  Triangles t;
  AddBox(&t, Vec3(-3, -0.1f, -3), Vec3(3, 0, 3));
  AddBox(&t, Vec3(-3, 3, -3), Vec3(3, 3.1f, 3));
  AddBox(&t, Vec3(-3.1f, 0, -3), Vec3(-3, 3, 3));
  AddBox(&t, Vec3(3, 0, -3), Vec3(3.1f, 3, 3));
  AddBox(&t, Vec3(-3, 0, -3.1f), Vec3(3, 3, -3));
  AddBox(&t, Vec3(-1, 0, 1), Vec3(0.5f, 0.8f, 2));
  AddBox(&t, Vec3(1.5f, 0, -2), Vec3(2.5f, 1.2f, -1));
  int quads = (triangles - int(t.size())) / 2;
  int nx = int(std::sqrt(quads * 1.5)), ny = quads / nx;
  auto p = [&](int i, int j) {
    float x = -1.1f + 2.2f * i / nx, y = 2.4f - 2.15f * j / ny;
    float z = -0.15f + 0.08f * std::sin(x * 14) + 0.03f * std::sin(y * 5 + x * 3) * (2.4f - y);
    return Vec3(x, y, z);
  };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      Vec3 n(0, 0, 1);
      t.push_back(p(i, j), p(i + 1, j), p(i + 1, j + 1), n, n, n, 1);
      t.push_back(p(i, j), p(i + 1, j + 1), p(i, j + 1), n, n, n, 1);
    }
  return t;
}

void BM_ZhouBuild(benchmark::State& state) {
  TriangleBuffers<CpuBackend> buffers;
  buffers.Upload(CurtainScene(int(state.range(0))));
  ZhouBuilder<CpuBackend> builder;
  KdTree<CpuBackend> tree;
  builder.Build(buffers.View(), &tree);
  KdBuildStats sum;
  for (auto _ : state) {
    builder.Build(buffers.View(), &tree);
    sum.init_ms += tree.stats.init_ms;
    sum.large_ms += tree.stats.large_ms;
    sum.small_ms += tree.stats.small_ms;
    sum.output_ms += tree.stats.output_ms;
  }
  double n = double(state.iterations());
  state.counters["triangles"] = double(buffers.size());
  state.counters["init_ms"] = sum.init_ms / n;
  state.counters["large_ms"] = sum.large_ms / n;
  state.counters["small_ms"] = sum.small_ms / n;
  state.counters["output_ms"] = sum.output_ms / n;
  state.counters["refs_per_tri"] = tree.stats.refs_per_triangle;
  state.counters["sah"] = tree.stats.sah_cost;
}
BENCHMARK(BM_ZhouBuild)->Arg(12800)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ReferenceBuild(benchmark::State& state) {
  TriangleBuffers<CpuBackend> buffers;
  buffers.Upload(CurtainScene(int(state.range(0))));
  KdTree<CpuBackend> tree;
  for (auto _ : state) BuildReferenceKdTree(buffers.View(), &tree);
  state.counters["triangles"] = double(buffers.size());
  state.counters["sah"] = tree.stats.sah_cost;
}
BENCHMARK(BM_ReferenceBuild)->Arg(12800)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();

// The 12.8k scene's tree and 320 x 320 camera rays from the room's corner toward the curtain, in
// the tracer's order (squares of 8 x 8 pixels, row by row inside); each camera ray's closest hit as a shadow ray's end,
// the light in the room's other corner.
struct WalkScene {
  TriangleBuffers<CpuBackend> buffers;
  KdTree<CpuBackend> tree;
  thrust::host_vector<LeafTriangle> leaf_tris;
  std::vector<Ray> camera, shadow;
  std::vector<float> shadow_tmax;
  WalkScene() {
    buffers.Upload(CurtainScene(12800));
    ZhouBuilder<CpuBackend> builder;
    builder.Build(buffers.View(), &tree);
    leaf_tris.resize(buffers.size());
    PackTriangles<CpuBackend>(buffers.View(), Data(leaf_tris));
    Vec3 eye(2.5f, 1.6f, 2.5f), light(-2.5f, 2.8f, 2.5f), forward = Normalize(Vec3(0, 1.2f, -0.15f) - eye);
    Vec3 right = Normalize(Cross(forward, Vec3(0, 1, 0))), up = Cross(right, forward);
    for (int i = 0; i < 320 * 320; ++i) {
      int block = i / 64, x = block % 40 * 8 + i % 8, y = block / 40 * 8 + i % 64 / 8;
      Ray r{eye, Normalize(forward + right * ((x + 0.5f) / 160 - 1) * 0.6f + up * (1 - (y + 0.5f) / 160) * 0.6f)};
      camera.push_back(r);
      Hit h;
      IntersectClosest(tree.View(), Leaves(), r, 0.0f, kInfinity, &h);
      Vec3 p = h.tri == kNoTriangle ? eye + r.d * 3.0f : eye + r.d * (h.t * 0.999f);
      shadow.push_back(Ray{light, Normalize(p - light)});
      shadow_tmax.push_back(Length(p - light));
    }
  }
  PackedLeafTriangles Leaves() const { return PackedLeafTriangles{tree.View().indices, Data(leaf_tris)}; }
};

const WalkScene& TheWalkScene() {
  static const WalkScene scene;
  return scene;
}

// Camera rays' closest hits: one by one (width 0) or in packets of 4, 8 or 16 lanes.
void BM_CameraRays(benchmark::State& state) {
  const WalkScene& s = TheWalkScene();
  int width = int(state.range(0));
  if (width > PacketWidth()) return state.SkipWithError("this CPU has no packet walk of that width");
  Hit hits[kPacketRays];
  for (auto _ : state) {
    for (size_t i = 0; i < s.camera.size(); i += kPacketRays) {
      int answered =
          width ? IntersectClosestPacket(s.tree.View(), s.Leaves(), &s.camera[i], (1 << kPacketRays) - 1, width, hits)
                : 0;
      for (int l = 0; l < kPacketRays; ++l)
        if (!(answered >> l & 1))
          IntersectClosest(s.tree.View(), s.Leaves(), s.camera[i + l], 0.0f, kInfinity, &hits[l]);
      benchmark::DoNotOptimize(hits);
    }
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(s.camera.size()));
}
BENCHMARK(BM_CameraRays)->Arg(0)->Arg(4)->Arg(8)->Arg(16)->Unit(benchmark::kMillisecond);

// Shadow rays from the light to the camera rays' hits, every surface half transparent (so each
// ray walks to its end): one by one (width 0) or in packets of 4, 8 or 16 lanes.
void BM_ShadowRays(benchmark::State& state) {
  const WalkScene& s = TheWalkScene();
  int width = int(state.range(0));
  if (width > PacketWidth()) return state.SkipWithError("this CPU has no packet walk of that width");
  auto half = [](const Hit&) { return Vec3(0.5f); };
  LaneSurface surfaces[kPacketRays];
  for (LaneSurface& f : surfaces) f = {[](const void*, const Hit&) { return Vec3(0.5f); }, nullptr};
  Vec3 tr[kPacketRays];
  for (auto _ : state) {
    for (size_t i = 0; i < s.shadow.size(); i += kPacketRays) {
      int answered = width ? TransmittancePacket(s.tree.View(), s.Leaves(), &s.shadow[i], &s.shadow_tmax[i],
                                                 (1 << kPacketRays) - 1, width, surfaces, nullptr, tr)
                           : 0;
      for (int l = 0; l < kPacketRays; ++l)
        if (!(answered >> l & 1))
          tr[l] = Transmittance(s.tree.View(), s.Leaves(), s.shadow[i + l], s.shadow_tmax[i + l], half);
      benchmark::DoNotOptimize(tr);
    }
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(s.shadow.size()));
}
BENCHMARK(BM_ShadowRays)->Arg(0)->Arg(4)->Arg(8)->Arg(16)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace sheer
