// The deepest trace depth where every path splits: a glass pane between two perfect mirrors
// facing each other. The queues grow with the paths the weight cutoff keeps, not as 2^depth, and
// the image stays finite.
#include <gtest/gtest.h>

#include "base/image.h"
#include "render/renderer.h"
#include "scene/load.h"
#include "test_support.h"

namespace sheer {
namespace {

TEST(DeepTrace, GlassBetweenFacingMirrorsAtDepth64StaysBoundedAndFinite) {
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
  Scene scene = LoadScene(dir + "/hall.json");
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

}  // namespace
}  // namespace sheer
