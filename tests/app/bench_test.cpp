// `sheer bench`: the machine-readable report, and the Embree peer tracing the frame's own rays.
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace sheer::test
