// Tracer: one still of the default scene (Tracer::Render through the frame loop's renderer),
// the curtain settled for 0.5 s first.
#include <benchmark/benchmark.h>

#include <memory>

#include "render/renderer.h"
#include "scene/load.h"

namespace sheer {
namespace {

// Arguments: width, height, trace depth.
void BM_TracerRender(benchmark::State& state) {
  Scene scene = LoadScene(SHEER_SOURCE_DIR "/scenes/default.json");
  scene.render.width = int(state.range(0));
  scene.render.height = int(state.range(1));
  scene.render.trace_depth = int(state.range(2));
  std::unique_ptr<Renderer> renderer = MakeRenderer(BackendKind::kCpu, scene);
  renderer->Step(0.5f);
  Image image;
  renderer->Render(scene.camera, &image);  // first frame grows the buffers
  double trace_ms = 0, shade_ms = 0, resolve_ms = 0;
  for (auto _ : state) {
    renderer->Render(scene.camera, &image);
    FrameTimings t = renderer->Timings();
    trace_ms += t.trace_ms;
    shade_ms += t.shade_ms;
    resolve_ms += t.resolve_ms;
  }
  double n = double(state.iterations());
  state.counters["threads"] = ThreadCount();
  state.counters["rays"] = double(renderer->Timings().rays);
  state.counters["trace_ms"] = trace_ms / n;
  state.counters["shade_ms"] = shade_ms / n;
  state.counters["resolve_ms"] = resolve_ms / n;
  state.SetItemsProcessed(state.iterations() * int64_t(renderer->Timings().rays));
}
BENCHMARK(BM_TracerRender)->Args({320, 320, 4})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace sheer
