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

TEST(KdtreeCommand, MissingSceneIsAOneLineError) {
  CommandResult r = RunSheer("kdtree no-such-scene.obj");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("no-such-scene.obj"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find('\n'), r.output.size() - 1) << r.output;
}

}  // namespace
}  // namespace sheer::test
