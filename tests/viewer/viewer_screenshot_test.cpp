// The viewer as a user runs it: real windows (under Xvfb where there is no display), real
// screenshots, pixel colours counted.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "base/image.h"
#include "test_support.h"

namespace sheer {
namespace {

// A small room (floor, back wall, a box), a 12 x 10 curtain in a strong wind, one light.
std::string WriteTestScene() {
  std::string dir = test::TempDir();
  test::WriteFile(dir + "/room.obj",
                  "v -2 0 -1\nv 2 0 -1\nv 2 0 3\nv -2 0 3\n"
                  "v -2 3 -1\nv 2 3 -1\n"
                  "v 0.6 0 0.5\nv 1.2 0 0.5\nv 1.2 0.6 0.5\nv 0.6 0.6 0.5\n"
                  "v 0.6 0.6 1.1\nv 1.2 0.6 1.1\nv 1.2 0 1.1\nv 0.6 0 1.1\n"
                  "f 1 3 2\nf 1 4 3\nf 1 2 6\nf 1 6 5\n"
                  "f 7 9 8\nf 7 10 9\nf 10 11 12\nf 10 12 9\nf 8 9 12\nf 8 12 13\nf 14 11 10\nf 14 10 7\n");
  return test::WriteFile(dir + "/scene.json", R"({
  "obj": "room.obj",
  "camera": {"position": [0, 1.3, 4], "target": [0, 1.1, 0], "up": [0, 1, 0], "fov": 55},
  "lights": [{"position": [0.5, 2.0, 1.5], "intensity": 25}],
  "ambient": 0.1,
  "materials": {"voile": {"type": "woven", "color": [0.9, 0.9, 0.9], "k_t": 0.3}},
  "curtain": {"columns": 12, "rows": 10, "width": 1.6, "height": 1.8, "rod_start": [-0.8, 2.3, -0.5],
              "material": "voile", "substeps": 4},
  "wind": {"direction": [0, 0, 1], "speed": 6, "gust_strength": 0.5, "gust_period": 1},
  "animation": {"fps": 30, "frames": 10},
  "render": {"width": 64, "height": 64, "trace_depth": 2}
})");
}

// Runs `sheer view` with the arguments in a window: on the display, else under xvfb-run.
// Returns false (and says why) where neither can be had.
bool RunViewer(const std::string& arguments, test::CommandResult* result, std::string* why) {
  std::string sheer = "'" + test::SheerBinary() + "' view --threads 1 " + arguments;
  const char* display = std::getenv("DISPLAY");
  if (display && *display) {
    *result = test::RunCommand(sheer);
  } else if (std::system("command -v xvfb-run > /dev/null 2>&1") == 0) {
    *result = test::RunCommand("xvfb-run -a -s '-screen 0 640x480x24' " + sheer);
  } else {
    *why = "no DISPLAY and no xvfb-run: the viewer tests need a display (install xvfb)";
    return false;
  }
  return true;
}

#define SHEER_VIEW(result, arguments)                                                        \
  test::CommandResult result;                                                                \
  {                                                                                          \
    std::string why;                                                                         \
    if (!RunViewer(arguments, &result, &why)) GTEST_SKIP() << why;                           \
    ASSERT_EQ(result.exit_code, 0) << "sheer view " << (arguments) << "\n" << result.output; \
  }

struct PixelCounts {
  int green = 0, yellow = 0, black = 0;
};
PixelCounts CountColours(const std::string& png) {
  Image image = ReadPng(png);
  PixelCounts c;
  for (const Vec3& p : image.pixels) {
    int r = ToSrgb8(p.x), g = ToSrgb8(p.y), b = ToSrgb8(p.z);
    c.green += g > 200 && r < 80 && b < 80;
    c.yellow += r > 200 && g > 200 && b < 80;
    c.black += r < 30 && g < 30 && b < 30;
  }
  return c;
}

// Pixels whose "is node-box green" differs between two screenshots.
int GreenPixelsThatDiffer(const std::string& a_png, const std::string& b_png) {
  Image a = ReadPng(a_png), b = ReadPng(b_png);
  int differ = 0;
  auto green = [](const Vec3& p) { return ToSrgb8(p.y) > 200 && ToSrgb8(p.x) < 80 && ToSrgb8(p.z) < 80; };
  for (size_t i = 0; i < a.pixels.size() && i < b.pixels.size(); ++i)
    differ += green(a.pixels[i]) != green(b.pixels[i]);
  return differ;
}

const char* kTracedOnly = " --layout traced --no-panel --window 64x64";

TEST(ViewerScreenshot, TracedImageMatchesSheerRenderOfTheSameCamera) {
  std::string scene = WriteTestScene(), dir = test::TempDir();
  // Paused before the first frame: the curtain as `sheer render --settle 0` sees it.
  SHEER_VIEW(view, "'" + scene + "'" + kTracedOnly + " --keys p --screenshot '" + dir + "/view.png'");
  test::CommandResult render = test::RunSheer("render '" + scene + "' --settle 0 --out '" + dir + "/render.png'");
  ASSERT_EQ(render.exit_code, 0) << render.output;
  Image a = ReadPng(dir + "/view.png"), b = ReadPng(dir + "/render.png");
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  ImageDifference d = CompareSrgb(a, b);
  EXPECT_LE(d.mean_abs, 1.0 / 255.0);
  EXPECT_LE(d.fraction_over, 0.01);
}

TEST(ViewerScreenshot, MovementKeysChangeTheImage) {
  std::string scene = WriteTestScene(), dir = test::TempDir();
  SHEER_VIEW(still, "'" + scene + "'" + kTracedOnly + " --keys p --screenshot '" + dir + "/still.png'");
  SHEER_VIEW(moved, "'" + scene + "'" + kTracedOnly + " --keys p,w,w,w,a,a --screenshot '" + dir + "/moved.png'");
  ImageDifference d = CompareSrgb(ReadPng(dir + "/still.png"), ReadPng(dir + "/moved.png"));
  EXPECT_GT(d.fraction_over, 0.1) << "moving the camera forward and left should change much of the image";
}

TEST(ViewerScreenshot, KdTreeViewShowsGreenNodeBoxesAYellowLightAndBlackEdges) {
  std::string scene = WriteTestScene(), dir = test::TempDir();
  SHEER_VIEW(view, "'" + scene + "' --kdtree --no-panel --window 200x200 --keys p --screenshot '" + dir + "/kd.png'");
  PixelCounts c = CountColours(dir + "/kd.png");
  EXPECT_GT(c.green, 200) << "node boxes";
  EXPECT_GT(c.yellow, 4) << "the light marker";
  EXPECT_GT(c.black, 100) << "triangle edges";
  // Without the kd-tree view there are no green boxes.
  SHEER_VIEW(traced, "'" + scene + "' --layout traced --no-panel --window 200x200 --keys p --screenshot '" + dir +
                         "/traced.png'");
  EXPECT_LT(CountColours(dir + "/traced.png").green, 5);
}

TEST(ViewerScreenshot, KdTreeBoxesFollowTheCloth) {
  std::string scene = WriteTestScene(), dir = test::TempDir();
  const std::string kd = "'" + scene + "' --kdtree --no-panel --window 200x200 --screenshot '" + dir;
  SHEER_VIEW(first, kd + "/a.png' --after 1");
  SHEER_VIEW(again, kd + "/b.png' --after 1");
  SHEER_VIEW(later, kd + "/c.png' --after 3");
  EXPECT_EQ(GreenPixelsThatDiffer(dir + "/a.png", dir + "/b.png"), 0) << "the same frame twice";
  EXPECT_GT(GreenPixelsThatDiffer(dir + "/a.png", dir + "/c.png"), 20) << "the tree rebuilt over the moved cloth";
}

TEST(ViewerScreenshot, SideLayoutShowsTheTracedImageLeftAndTheKdTreeRight) {
  std::string scene = WriteTestScene(), dir = test::TempDir();
  SHEER_VIEW(view, "'" + scene + "' --no-panel --window 256x128 --keys p --screenshot '" + dir + "/side.png'");
  Image image = ReadPng(dir + "/side.png");
  ASSERT_EQ(image.width, 256);
  int green[2] = {0, 0};
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const Vec3& p = image.At(x, y);
      green[x >= 128] += ToSrgb8(p.y) > 200 && ToSrgb8(p.x) < 80 && ToSrgb8(p.z) < 80;
    }
  EXPECT_LT(green[0], 5) << "the traced image has no node boxes";
  EXPECT_GT(green[1], 100) << "the kd-tree view does";
}

TEST(ViewerCommand, BadOptionsGiveOneClearLine) {
  test::CommandResult keys = test::RunSheer("view --keys w,nosuchkey");
  EXPECT_EQ(keys.exit_code, 1);
  EXPECT_NE(keys.output.find("unknown key 'nosuchkey'"), std::string::npos) << keys.output;
  test::CommandResult window = test::RunSheer("view --window 12");
  EXPECT_EQ(window.exit_code, 1);
  EXPECT_NE(window.output.find("--window takes WIDTHxHEIGHT"), std::string::npos) << window.output;
}

}  // namespace
}  // namespace sheer
