// kd-tree build benchmarks: the Zhou builder on a folded, curtain-like grid with a few room boxes
// at 12.8k, 100k and 1M triangles, and the reference SAH builder (O(N log N)) at the same sizes.
#include <benchmark/benchmark.h>

#include <cmath>

#include "kdtree/kdtree.h"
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

}  // namespace
}  // namespace sheer
