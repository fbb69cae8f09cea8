// `sheer bench`: the machine-readable report, the Embree peer tracing the frame's own rays, and
// scripts/bench-pairs.sh comparing two builds.
#include <gtest/gtest.h>

#include <algorithm>

#include <nlohmann/json.hpp>

#include "test_support.h"

namespace sheer::test {
namespace {

nlohmann::json BenchJson(const CommandResult& r) {
  size_t brace = r.output.find('{');
  return brace == std::string::npos ? nlohmann::json() : nlohmann::json::parse(r.output.substr(brace));
}

TEST(CmdBench, JsonReportsEveryStageAndTheRays) {
  CommandResult r = RunSheer("bench --width 32 --height 24 --frames 3 --warmup 1 --threads 2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json j = BenchJson(r);
  EXPECT_EQ(j["width"], 32);
  EXPECT_EQ(j["height"], 24);
  EXPECT_EQ(j["frames"], 3);
  EXPECT_GT(j["triangles"].get<int>(), 10000);  // the room and the curtain
  EXPECT_GE(j["rays_per_frame"].get<int>(), 32 * 24);
  EXPECT_GT(j["fps"].get<double>(), 0);
  double stages = 0;
  for (const char* stage : {"cloth", "refresh", "build", "trace", "shade", "resolve"}) {
    ASSERT_TRUE(j["median_ms"].contains(stage)) << stage;
    EXPECT_GE(j["median_ms"][stage].get<double>(), 0) << stage;
    EXPECT_LE(j["p10_ms"][stage].get<double>(), j["p90_ms"][stage].get<double>()) << stage;
    stages += j["median_ms"][stage].get<double>();
  }
  EXPECT_GT(j["median_ms"]["frame"].get<double>(), 0);
  EXPECT_GT(stages, 0);
}

// A frame larger than one of the tracer's default tiles (2^17 pixels): the peer still gets every
// ray of the frame, not only the last tile's.
TEST(CmdBench, EmbreePeerTracesEveryRayOfTheFrame) {
  CommandResult r = RunSheer("bench --width 400 --height 400 --depth 2 --frames 1 --warmup 0 --peer embree --json");
  if (r.exit_code != 0 && r.output.find("has no Embree") != std::string::npos)
    GTEST_SKIP() << "this build has no Embree peer";
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json j = BenchJson(r);
  ASSERT_TRUE(j.contains("peer")) << r.output;
  EXPECT_EQ(j["peer"]["name"], "embree");
  EXPECT_GE(j["rays_per_frame"].get<int>(), 400 * 400);
  EXPECT_EQ(j["peer"]["rays_per_frame"], j["rays_per_frame"]);
  for (const char* key : {"build_ms", "trace_single_ms", "trace_packet_ms", "our_trace_same_rays_ms", "build_ratio",
                          "trace_ratio_single", "trace_ratio_packet"})
    EXPECT_GT(j["peer"][key].get<double>(), 0) << key;
}

// scripts/bench-pairs.sh: two binaries alternated, a line per stage with both binaries' medians
// pair by pair, the median ratio and the pairs the new one won; a bad binary or bench option is
// an error, not a table.
TEST(CmdBench, PairsScriptComparesTwoBinariesStageByStage) {
  std::string script = "bash " + std::string(SHEER_SOURCE_DIR) + "/scripts/bench-pairs.sh";
  std::string sheer = SheerBinary();
  CommandResult r = RunCommand(script + " -n 3 " + sheer + " " + sheer +
                               " --width 8 --height 8 --frames 2 --warmup 0 --curtain 10x8 --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("3 pairs of `bench --width 8"), std::string::npos) << r.output;
  for (const char* stage : {"cloth", "refresh", "build", "trace", "shade", "resolve", "frame"}) {
    size_t line = r.output.find(std::string("\n") + stage + " ");
    ASSERT_NE(line, std::string::npos) << stage << "\n" << r.output;
    std::string row = r.output.substr(line + 1, r.output.find('\n', line + 1) - line - 1);
    EXPECT_EQ(std::count(row.begin(), row.end(), '/'), 4) << row;  // three runs of each binary
    EXPECT_NE(row.find("median ratio "), std::string::npos) << row;
    EXPECT_NE(row.find(" of 3"), std::string::npos) << row;
  }
  EXPECT_EQ(RunCommand(script + " " + sheer + " /nonexistent/sheer").exit_code, 2);
  CommandResult bad = RunCommand(script + " -n 1 " + sheer + " " + sheer + " --width 0");
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_NE(bad.output.find("--width"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace sheer::test
