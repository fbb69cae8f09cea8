// The constraint passes themselves: the CPU's fused passes against one pass per colour.
#include <gtest/gtest.h>

#include <vector>

#include "base/rng.h"
#include "cloth/cloth_impl.h"

namespace sheer {
namespace {

// Solves every colour once over positions jittered off the rest grid, with the passes fused (the
// CPU's schedule) or one colour per pass in short runs (the GPU's schedule).
std::vector<Vec3> SolveOnce(const Scene& scene, bool fuse, int* pass_count) {
  ClothSimulation<CpuBackend> cloth;
  cloth.Init(scene);
  const ClothConfig& g = cloth.Config();
  std::vector<Vec3> x = cloth.Positions();
  Rng rng(7);
  for (size_t i = size_t(g.nx); i < x.size(); ++i)
    x[i] = x[i] + Vec3(rng.Uniform() - 0.5f, rng.Uniform() - 0.5f, rng.Uniform() - 0.5f) * (0.5f * g.dx);
  float h = float(kClothStep / g.substeps);
  cloth::EdgeColour colours[cloth::kMaxColours];
  int colour_count = cloth::EdgeColours(g, g.stretch_compliance / (h * h), g.bend_compliance / (h * h), colours);
  cloth::ColourPass passes[cloth::kMaxColours];
  *pass_count = cloth::ColourPasses(colours, colour_count, fuse, passes);
  cloth::ClothState s{};
  s.x = x.data();
  for (int p = 0; p < *pass_count; ++p) cloth::SolvePass<CpuBackend>(g, s, passes[p], 0);
  return x;
}

TEST(ClothPasses, FusedPassesGiveTheSamePositionsAsOnePassPerColour) {
  for (bool rings : {false, true}) {
    Scene scene;
    scene.curtain.enabled = true;
    scene.curtain.columns = 37;
    scene.curtain.rows = 23;
    scene.curtain.sliding_rings = rings;
    int fused_passes = 0, colour_passes = 0;
    std::vector<Vec3> fused = SolveOnce(scene, true, &fused_passes);
    std::vector<Vec3> by_colour = SolveOnce(scene, false, &colour_passes);
    EXPECT_EQ(fused_passes, 8);
    EXPECT_EQ(colour_passes, 16);
    ASSERT_EQ(fused.size(), by_colour.size());
    for (size_t i = 0; i < fused.size(); ++i)
      ASSERT_EQ(fused[i], by_colour[i]) << "particle " << i << " rings " << rings;
  }
}

}  // namespace
}  // namespace sheer
