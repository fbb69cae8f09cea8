// A short version of scripts/long-run.sh: frames of the full loop through `sheer bench --check`,
// which fails on resident memory growing after warm-up or on a non-finite pixel or cloth corner.
#include <gtest/gtest.h>

#include "test_support.h"

namespace sheer {
namespace {

TEST(CmdLongRun, TwoHundredFramesKeepMemoryFlatAndEverythingFinite) {
  test::CommandResult r = test::RunSheer(
      "bench --width 16 --height 16 --depth 4 --curtain 10x8 --warmup 20 --frames 200 --check --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("frame 20: resident"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("frame 220: resident"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;
}

TEST(CmdLongRun, WithoutWarmUpTheFirstFrameIsTheBaseline) {
  test::CommandResult r = test::RunSheer("bench --width 8 --height 8 --warmup 0 --frames 3 --check --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("frame 3: resident"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace sheer
