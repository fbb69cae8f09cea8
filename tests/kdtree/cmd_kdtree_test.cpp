#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "test_support.h"

namespace sheer::test {
namespace {

TEST(KdtreeCommand, ValidatesAModelAndPrintsJson) {
  SHEER_REQUIRE_MODEL(path, "cornell-box/CornellBox-Original.obj");
  CommandResult r = RunSheer("kdtree '" + path + "' --validate 600 --repeat 3 --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // Warnings (if any) come first on stderr; the JSON object is the rest
  nlohmann::json j = nlohmann::json::parse(r.output.substr(r.output.find('{')));
  EXPECT_EQ(j["mismatches"], 0);
  EXPECT_EQ(j["reference_mismatches"], 0);
  EXPECT_EQ(j["rays"], 600);
  EXPECT_GT(j["triangles"].get<int>(), 0);
  for (const char* key : {"build_ms", "nodes", "leaves", "depth", "refs_per_triangle", "sah_cost", "reference_sah_cost",
                          "reference_build_ms", "traversal_cost_per_ray"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_GE(j["refs_per_triangle"].get<double>(), 1.0);
}

nlohmann::json RunKdtreeJson(const std::string& arguments) {
  CommandResult r = RunSheer("kdtree " + arguments + " --json");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  size_t brace = r.output.find('{');
  return brace == std::string::npos ? nlohmann::json() : nlohmann::json::parse(r.output.substr(brace));
}

// The default scene (room and the curtain after 1 s of wind): the Zhou tree, as the frame loop
// builds it and with perfect splits, within 1.10x of the reference's SAH cost and 1.15x of its
// traversal cost, no mismatches.
TEST(KdtreeCommand, DefaultSceneTreeIsCloseToTheReference) {
  for (const char* mode : {"", " --perfect-splits"}) {
    nlohmann::json j = RunKdtreeJson(std::string("--validate 1000") + mode);
    ASSERT_TRUE(j.contains("sah_ratio")) << mode;
    EXPECT_EQ(j["perfect_splits"], *mode != 0);
    EXPECT_EQ(j["mismatches"], 0) << mode;
    EXPECT_EQ(j["reference_mismatches"], 0) << mode;
    EXPECT_LT(j["sah_ratio"].get<double>(), 1.10) << mode;
    EXPECT_LT(j["traversal_cost_ratio"].get<double>(), 1.15) << mode;
  }
}

TEST(KdtreeCommand, BuildsAndValidatesSyntheticScenes) {
  for (const char* name : {"flat", "soup", "coplanar"}) {
    nlohmann::json j = RunKdtreeJson(std::string("--synthetic ") + name + " --validate 500");
    ASSERT_TRUE(j.contains("mismatches")) << name;
    EXPECT_EQ(j["mismatches"], 0) << name;
    EXPECT_EQ(j["reference_mismatches"], 0) << name;
    EXPECT_GT(j["triangles"].get<int>(), 1000) << name;
  }
  CommandResult r = RunSheer("kdtree --synthetic nonsense");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("nonsense"), std::string::npos) << r.output;
}

TEST(KdtreeCommand, MissingSceneIsAOneLineError) {
  CommandResult r = RunSheer("kdtree no-such-scene.obj");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("no-such-scene.obj"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find('\n'), r.output.size() - 1) << r.output;
}

}  // namespace
}  // namespace sheer::test
