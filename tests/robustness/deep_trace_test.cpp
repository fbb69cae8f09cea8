// The deepest trace depth where every path splits: a glass pane between two perfect mirrors
// facing each other. The queues grow with the paths the weight cutoff keeps, not as 2^depth, and
// the image stays finite.
#include <gtest/gtest.h>

#include "base/image.h"
#include "render/frame_loop.h"
#include "render/renderer.h"
#include "scene/load.h"
#include "test_support.h"

namespace sheer {
namespace {

Scene MirrorHall() {
  std::string dir = test::TempDir();
  test::WriteFile(dir + "/hall.mtl", "newmtl mirror\nKd 0 0 0\nKs 1 1 1\nillum 3\nnewmtl glass\nillum 7\nNi 1.5\n");
  test::WriteFile(dir + "/hall.obj",
                  "mtllib hall.mtl\nusemtl mirror\n"
                  "v -5 -5 -1\nv 5 -5 -1\nv 5 5 -1\nv -5 5 -1\nv -5 -5 1\nv 5 -5 1\nv 5 5 1\nv -5 5 1\n"
                  "f 1 2 3 4\nf 8 7 6 5\nusemtl glass\nv -5 -5 0.3\nv 5 -5 0.3\nv 5 5 0.3\nv -5 5 0.3\nf 9 10 11 12\n");
  test::WriteFile(dir + "/hall.json",
                  R"({"obj": "hall.obj", "render": {"width": 16, "height": 16, "trace_depth": 64},
                      "camera": {"position": [0, 0, 0.6], "target": [0.3, 0.2, 0], "fov": 60},
                      "lights": [{"position": [0, 0, 0.5], "intensity": 1}]})");
  return LoadScene(dir + "/hall.json");
}

TEST(DeepTrace, GlassBetweenFacingMirrorsAtDepth64StaysBoundedAndFinite) {
  Scene scene = MirrorHall();
  std::unique_ptr<Renderer> renderer = MakeRenderer(BackendKind::kCpu, scene);
  Image image;
  renderer->Render(scene.camera, &image);
  FrameTimings t = renderer->Timings();
  const uint64_t pixels = 16 * 16;
  // Every ray splits at the glass: 2^64 paths; the 1e-3 weight cutoff keeps a few hundred a pixel
  EXPECT_GT(t.rays, 64 * pixels) << "the secondary rays were not traced";
  EXPECT_LT(t.rays, 2000 * pixels);
  EXPECT_EQ(t.nonfinite_pixels, 0u);
  EXPECT_GT(MaxComponent(image.At(8, 8)), 0.0f) << "the light reaches the camera through the glass";
}

// A tile whose queues would pass the ray budget is traced again in halves: the memory stays
// bounded and the image is the same, pixel for pixel.
TEST(DeepTrace, TileOverItsRayBudgetIsSplitAndTheImageIsUnchanged) {
  Scene scene = MirrorHall();
  FrameLoop<CpuBackend> loop;
  loop.Init(scene, scene.render);
  Image whole, split;
  loop.Render(scene.camera, &whole);
  uint64_t rays = loop.timings.rays;
  EXPECT_EQ(loop.FrameTracer().timings.tiles, 1u);
  loop.settings.max_tile_rays = 4096;
  loop.Render(scene.camera, &split);
  ASSERT_GT(rays, 4 * uint64_t(loop.settings.max_tile_rays)) << "the budget must force splits";
  EXPECT_EQ(loop.timings.rays, rays);
  EXPECT_GE(loop.FrameTracer().timings.tiles, rays / loop.settings.max_tile_rays);
  ASSERT_EQ(whole.pixels.size(), split.pixels.size());
  for (size_t i = 0; i < whole.pixels.size(); ++i) {
    ASSERT_EQ(whole.pixels[i].x, split.pixels[i].x) << "pixel " << i;
    ASSERT_EQ(whole.pixels[i].y, split.pixels[i].y) << "pixel " << i;
    ASSERT_EQ(whole.pixels[i].z, split.pixels[i].z) << "pixel " << i;
  }
}

}  // namespace
}  // namespace sheer
