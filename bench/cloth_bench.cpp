// Cloth: one fixed 1/60 s step of the curtain (XPBD, graph-coloured passes).
#include <benchmark/benchmark.h>

#include "cloth/cloth.h"

namespace sheer {
namespace {

// Arguments: columns, rows, substeps, wind speed (m/s).
void BM_ClothStep(benchmark::State& state) {
  Scene scene;
  scene.curtain.enabled = true;
  scene.curtain.columns = int(state.range(0));
  scene.curtain.rows = int(state.range(1));
  scene.curtain.substeps = int(state.range(2));
  scene.wind.speed = float(state.range(3));
  ClothSimulation<CpuBackend> cloth;
  cloth.Init(scene);
  cloth.Step(1.0f);  // settle into motion first
  for (auto _ : state) cloth.Step(float(kClothStep));
  state.counters["threads"] = ThreadCount();
  state.counters["particles"] = double(scene.curtain.columns) * scene.curtain.rows;
  state.SetItemsProcessed(state.iterations() * scene.curtain.columns * scene.curtain.rows);
}
BENCHMARK(BM_ClothStep)->Args({100, 128, 20, 2})->Args({100, 64, 20, 2})->Unit(benchmark::kMillisecond);

void BM_ClothWriteTriangles(benchmark::State& state) {
  Scene scene;
  scene.curtain.enabled = true;
  scene.curtain.columns = 100;
  scene.curtain.rows = 128;
  ClothSimulation<CpuBackend> cloth;
  cloth.Init(scene);
  cloth.Step(1.0f);
  TriangleBuffers<CpuBackend> tris;
  for (auto* v : {&tris.p0, &tris.p1, &tris.p2, &tris.n0, &tris.n1, &tris.n2}) v->resize(cloth.TriangleCount());
  tris.material.resize(cloth.TriangleCount());
  for (auto _ : state) cloth.WriteTriangles(&tris, 0, 0);
  state.SetItemsProcessed(state.iterations() * cloth.TriangleCount());
}
BENCHMARK(BM_ClothWriteTriangles)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace sheer
