// `sheer bsdf` as a user runs it.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "test_support.h"

namespace sheer {
namespace {

TEST(BsdfCommand, EvalPrintsEveryLobeAsJson) {
  auto r = test::RunSheer("bsdf eval --wo 30,0 --wi 150,180 --param roughness=0.5 --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* key : {"\"openness\"", "\"delta\"", "\"reflection\"", "\"transmission\"", "\"body\"", "\"f\""})
    EXPECT_NE(r.output.find(key), std::string::npos) << key << " missing in " << r.output;
}

TEST(BsdfCommand, BadParameterIsOneClearLine) {
  auto r = test::RunSheer("bsdf eval --param roughness=7");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("roughness must be in [0.02, 1], got 7"), std::string::npos) << r.output;
  r = test::RunSheer("bsdf eval --wo 30");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("--wo takes THETA,PHI"), std::string::npos) << r.output;
  r = test::RunSheer("bsdf eval --param type=velvet");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("unknown material type 'velvet'"), std::string::npos) << r.output;
}

TEST(BsdfCommand, FurnaceOfWhiteLambertIsOne) {
  auto r = test::RunSheer("bsdf furnace --param type=lambert --param color=1 --samples 2000 --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json out = nlohmann::json::parse(r.output);
  ASSERT_EQ(out["albedo"].size(), 90u) << "incident angles 0..89 degrees";
  for (const auto& row : out["albedo"]) {
    EXPECT_NEAR(row["total"][0].get<double>(), 1.0, 1e-3) << "theta " << row["theta"];
    EXPECT_EQ(row["transmitted"][0].get<double>(), 0.0);
  }
}

TEST(BsdfCommand, PlotWritesPngs) {
  std::string dir = test::TempDir();
  auto r = test::RunSheer("bsdf plot --out '" + dir + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* name : {"woven_polar.png", "woven_hemisphere.png", "woven_furnace.png"}) {
    std::string path = dir + "/" + name;
    ASSERT_TRUE(std::filesystem::exists(path)) << path;
    EXPECT_GT(std::filesystem::file_size(path), 10000u) << path;
  }
}

}  // namespace
}  // namespace sheer
