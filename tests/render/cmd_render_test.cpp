// `sheer render` as a user runs it: stills, sequences, videos and clear errors.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "base/image.h"
#include "test_support.h"

namespace sheer {
namespace {

namespace fs = std::filesystem;
using test::RunSheer;

TEST(CmdRender, DefaultSceneStill) {
  std::string out = test::TempDir() + "/still.png";
  auto r = RunSheer("render --width 32 --height 24 --settle 0.1 --threads 2 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  Image image = ReadPng(out);
  EXPECT_EQ(image.width, 32);
  EXPECT_EQ(image.height, 24);
  EXPECT_NE(r.output.find("build"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("trace"), std::string::npos) << r.output;
}

TEST(CmdRender, BareObjToPfm) {
  SHEER_REQUIRE_MODEL(model, "cornell-box/CornellBox-Original.obj");
  std::string out = test::TempDir() + "/box.pfm";
  auto r = RunSheer("render '" + model + "' --width 16 --height 12 --depth 1 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  Image image = ReadPfm(out);
  EXPECT_EQ(image.width, 16);
  EXPECT_EQ(image.height, 12);
}

TEST(CmdRender, FramesWriteANumberedSequence) {
  std::string dir = test::TempDir();
  auto r = RunSheer("render --frames 1:3 --width 16 --height 16 --settle 0 --out " + dir + "/f.png");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(dir + "/f_0000.png"));
  EXPECT_TRUE(fs::exists(dir + "/f_0001.png"));
  EXPECT_TRUE(fs::exists(dir + "/f_0002.png"));
  EXPECT_FALSE(fs::exists(dir + "/f_0003.png"));
}

TEST(CmdRender, VideoThroughFfmpeg) {
  std::string dir = test::TempDir();
  if (std::system("command -v ffmpeg > /dev/null 2>&1") != 0) GTEST_SKIP() << "ffmpeg not installed";
  auto r = RunSheer("render --frames 0:3 --width 32 --height 18 --settle 0 --video " + dir + "/v.mp4");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(fs::exists(dir + "/v.mp4"));
  EXPECT_GT(fs::file_size(dir + "/v.mp4"), 100u);
}

TEST(CmdRender, VideoWithoutFfmpegIsAClearError) {
  const char* path = std::getenv("PATH");
  std::string saved = path ? path : "";
  setenv("PATH", "/nonexistent", 1);
  auto r = RunSheer("render --frames 0:2 --width 8 --height 8 --settle 0 --video " + test::TempDir() + "/v.mp4");
  setenv("PATH", saved.c_str(), 1);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("ffmpeg"), std::string::npos) << r.output;
}

TEST(CmdRender, MissingSceneIsAOneLineError) {
  std::string missing = test::TempDir() + "/missing.json";
  auto r = RunSheer("render " + missing);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("missing.json"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find('\n'), r.output.size() - 1) << r.output;
}

TEST(CmdRender, BadFramesIsAClearError) {
  auto r = RunSheer("render --frames 5:2 --width 8 --height 8");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("--frames"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace sheer
