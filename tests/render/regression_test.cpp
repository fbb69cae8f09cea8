// Small renders of the default scene and a Cornell box against checked-in references.
// After an intended change, rewrite the references and look at them before committing:
//   SHEER_UPDATE_REFERENCES=1 build/tests/test_render --gtest_filter='Regression.*'
#include <gtest/gtest.h>

#include <cstring>

#include <cstdlib>
#include <filesystem>

#include "base/image.h"
#include "render/frame_loop.h"
#include "render/renderer.h"
#include "scene/load.h"
#include "test_support.h"

namespace sheer {
namespace {

std::string ReferencePath(const std::string& name) {
  return std::string(SHEER_SOURCE_DIR) + "/tests/render/references/" + name;
}

Image RenderStill(Scene scene, int width, int height, float settle) {
  scene.render.width = width;
  scene.render.height = height;
  std::unique_ptr<Renderer> renderer = MakeRenderer(BackendKind::kCpu, scene);
  if (settle > 0) renderer->Step(settle);
  Image image;
  renderer->Render(scene.camera, &image);
  EXPECT_EQ(renderer->Timings().nonfinite_pixels, 0u);
  for (const Vec3& p : image.pixels) EXPECT_TRUE(IsFinite(p));
  return image;
}

// Mean difference under 1/255 and 99 % of the pixels within 4/255, in sRGB.
void ExpectMatchesReference(const Image& image, const std::string& name) {
  std::string path = ReferencePath(name);
  if (const char* update = std::getenv("SHEER_UPDATE_REFERENCES"); update && *update) {
    WritePng(path, image);
    GTEST_SKIP() << "wrote " << path;
  }
  ASSERT_TRUE(std::filesystem::exists(path)) << path << " is missing; run with SHEER_UPDATE_REFERENCES=1";
  Image reference = ReadPng(path);
  ASSERT_EQ(reference.width, image.width);
  ASSERT_EQ(reference.height, image.height);
  ImageDifference d = CompareSrgb(image, reference);
  EXPECT_LT(d.mean_abs, 1.0 / 255) << name;
  EXPECT_LT(d.fraction_over, 0.01) << name;
}

TEST(Regression, DefaultScene) {
  // The curtain as it is hung, before any simulation, so tuning the cloth leaves this image alone
  Scene scene = LoadScene(std::string(SHEER_SOURCE_DIR) + "/scenes/default.json");
  Image image = RenderStill(scene, 64, 48, 0);
  ExpectMatchesReference(image, "default_64x48.png");
}

TEST(Regression, DefaultSceneIsLitThroughTheWindow) {
  Scene scene = LoadScene(std::string(SHEER_SOURCE_DIR) + "/scenes/default.json");
  ASSERT_GE(scene.lights.size(), 1u);
  // The first light is the one outside; without it only the dim lamp and ambient light are left
  Scene dark = scene;
  dark.lights.erase(dark.lights.begin());
  Image lit = RenderStill(scene, 64, 48, 0);
  Image unlit = RenderStill(dark, 64, 48, 0);
  double lit_sum = 0, unlit_sum = 0, curtain_lit = 0, curtain_unlit = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) {
      lit_sum += Average(lit.At(x, y));
      unlit_sum += Average(unlit.At(x, y));
    }
  // The curtain in front of the window (the middle of the view) glows with the light behind it
  for (int y = 16; y < 24; ++y)
    for (int x = 28; x < 36; ++x) {
      curtain_lit += Average(lit.At(x, y));
      curtain_unlit += Average(unlit.At(x, y));
    }
  EXPECT_GT(lit_sum, 2 * unlit_sum);
  EXPECT_GT(curtain_lit, 5 * curtain_unlit);
}

TEST(Regression, CornellBoxWithMirrors) {
  SHEER_REQUIRE_MODEL(path, "cornell-box/CornellBox-Mirror.obj");
  Image image = RenderStill(LoadScene(path), 64, 64, 0);
  ExpectMatchesReference(image, "cornell_mirror_64.png");
}

}  // namespace
}  // namespace sheer

namespace sheer {
namespace {

// The default scene's first frame at width x height, rendered before and after change(&settings);
// the two images must be equal pixel for pixel. Returns the rays of the first render.
template <class F>
uint64_t ExpectSettingKeepsTheImage(int width, int height, F change) {
  Scene scene = LoadScene(std::string(SHEER_SOURCE_DIR) + "/scenes/default.json");
  scene.render.width = width;
  scene.render.height = height;
  FrameLoop<CpuBackend> loop;
  loop.Init(scene, scene.render);
  loop.Step(1.0f / 30);
  Image before, after;
  loop.Render(scene.camera, &before);
  uint64_t rays = loop.timings.rays;
  change(&loop.settings);
  loop.Render(scene.camera, &after);
  EXPECT_EQ(before.pixels.size(), after.pixels.size());
  for (size_t i = 0; i < before.pixels.size() && i < after.pixels.size(); ++i)
    if (!(before.pixels[i] == after.pixels[i])) {
      ADD_FAILURE() << "pixel " << i << " differs";
      break;
    }
  return rays;
}

TEST(FrameLoop, TilesDoNotChangeTheImage) {
  // The queues hold a tile of pixels at a time; any tile size gives the same picture.
  uint64_t rays = ExpectSettingKeepsTheImage(40, 30, [](TracerSettings* s) { s->tile_pixels = 97; });
  EXPECT_GT(rays, uint64_t(40 * 30)) << "the scene's glass, mirror and curtain spawn secondary rays";
  // Tiles that start and stop inside bands of whole rows trace those rows in row order, the whole
  // bands in squares (a width that is no multiple of the squares' side)
  ExpectSettingKeepsTheImage(44, 30, [](TracerSettings* s) { s->tile_pixels = 1000; });
}

TEST(FrameLoop, ShadowCacheDoesNotChangeTheImage) {
  // Shadow rays that test the last opaque occluder first give the walk's answer, bit for bit
  ExpectSettingKeepsTheImage(96, 96, [](TracerSettings* s) { s->shadow_cache = false; });
}

}  // namespace
}  // namespace sheer

namespace sheer {
namespace {

// The CPU renderer of the default scene after one frame at 32 x 24.
std::unique_ptr<Renderer> RenderedDefaultFrame() {
  Scene scene = LoadScene(std::string(SHEER_SOURCE_DIR) + "/scenes/default.json");
  scene.render.width = 32;
  scene.render.height = 24;
  std::unique_ptr<Renderer> renderer = MakeRenderer(BackendKind::kCpu, scene);
  Image image;
  renderer->Render(scene.camera, &image);
  return renderer;
}

TEST(Renderer, CapturedRaysAreTheFramesRays) {
  // Inside the closed room every camera ray hits something; the captured levels hold every ray.
  std::unique_ptr<Renderer> renderer = RenderedDefaultFrame();
  std::vector<RayBatch> batches = renderer->CapturedRays();
  ASSERT_GE(batches.size(), 2u);
  ASSERT_EQ(batches[0].size(), 32u * 24u);
  uint64_t total = 0;
  for (const RayBatch& b : batches) total += b.size();
  EXPECT_EQ(total, renderer->Timings().rays);
  HitDistances t;
  renderer->TraceBatch(batches[0], &t);
  ASSERT_EQ(t.size(), batches[0].size());
  for (float d : t) EXPECT_TRUE(d > 0 && d < 20) << d;
}

// The peer's batch of every level (camera rays from the eye, spawned rays from many origins, in
// packets where they can be) traced as a whole gives each ray's distance as tracing it alone does,
// bit for bit, bounded rays (walked one by one) among them.
TEST(Renderer, TraceBatchIsEveryRayAlone) {
  std::unique_ptr<Renderer> renderer = RenderedDefaultFrame();
  RayBatch all;
  for (const RayBatch& level : renderer->CapturedRays()) {
    all.origin.insert(all.origin.end(), level.origin.begin(), level.origin.end());
    all.direction.insert(all.direction.end(), level.direction.begin(), level.direction.end());
    all.tmax.insert(all.tmax.end(), level.tmax.begin(), level.tmax.end());
  }
  ASSERT_GT(all.size(), 32u * 24u);
  for (size_t i = 0; i < all.size(); i += 7) all.tmax[i] = 0.8f;
  HitDistances together;
  renderer->TraceBatch(all, &together);
  ASSERT_EQ(together.size(), all.size());
  int mismatches = 0, hits = 0, bounded_misses = 0;
  for (size_t i = 0; i < all.size(); ++i) {
    RayBatch one;
    one.origin = {all.origin[i]};
    one.direction = {all.direction[i]};
    one.tmax = {all.tmax[i]};
    HitDistances alone;
    renderer->TraceBatch(one, &alone);
    if (std::memcmp(&alone[0], &together[i], sizeof(float)) != 0 && mismatches++ == 0)
      ADD_FAILURE() << "ray " << i << ": alone " << alone[0] << ", in the batch " << together[i];
    hits += together[i] < kInfinity;
    bounded_misses += i % 7 == 0 && together[i] == kInfinity;
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(hits, int(all.size()) / 2);
  EXPECT_GT(bounded_misses, 0) << "no bounded ray stopped short of its hit";
}

}  // namespace
}  // namespace sheer

namespace sheer {
namespace {

TEST(Renderer, CudaRendersTheCpuImage) {
  if (!CudaBackendBuilt() || CudaDeviceCount() == 0) GTEST_SKIP() << "no CUDA backend or device";
  Scene scene = LoadScene(std::string(SHEER_SOURCE_DIR) + "/scenes/default.json");
  Image cpu = RenderStill(scene, 96, 72, 0.2f);
  scene.render.width = 96;
  scene.render.height = 72;
  std::unique_ptr<Renderer> renderer = MakeRenderer(BackendKind::kCuda, scene);
  renderer->Step(0.2f);
  Image cuda;
  renderer->Render(scene.camera, &cuda);
  ImageDifference d = CompareSrgb(cpu, cuda, 1.0 / 255);
  EXPECT_LT(d.mean_abs, 0.5 / 255);
  EXPECT_LT(d.fraction_over, 0.01);
}

}  // namespace
}  // namespace sheer
