// The constraint passes themselves: the CPU's fused passes against one pass per colour.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "base/rng.h"
#include "cloth/cloth_impl.h"

namespace sheer {
namespace {

// A scene with only a curtain of columns x rows particles.
Scene CurtainScene(int columns, int rows) {
  Scene scene;
  scene.curtain.enabled = true;
  scene.curtain.columns = columns;
  scene.curtain.rows = rows;
  return scene;
}

// A curtain's positions jittered off the rest grid (the rod's row kept) and its constraint colours.
struct Jittered {
  ClothSimulation<CpuBackend> cloth;
  std::vector<Vec3> x;
  cloth::EdgeColour colours[cloth::kMaxColours];
  int colour_count = 0;
  explicit Jittered(const Scene& scene) {
    cloth.Init(scene);
    const ClothConfig& g = cloth.Config();
    x = cloth.Positions();
    Rng rng(7);
    for (size_t i = size_t(g.nx); i < x.size(); ++i)
      x[i] = x[i] + Vec3(rng.Uniform() - 0.5f, rng.Uniform() - 0.5f, rng.Uniform() - 0.5f) * (0.5f * g.dx);
    float h = float(kClothStep / g.substeps);
    colour_count = cloth::EdgeColours(g, g.stretch_compliance / (h * h), g.bend_compliance / (h * h), colours);
  }
};

// Solves every colour once over the jittered positions, with the passes fused (the CPU's
// schedule) or one colour per pass in short runs (the GPU's schedule).
std::vector<Vec3> SolveOnce(const Scene& scene, bool fuse, int* pass_count) {
  Jittered j(scene);
  cloth::ColourPass passes[cloth::kMaxColours];
  *pass_count = cloth::ColourPasses(j.colours, j.colour_count, fuse, passes);
  // Fused, a work item is whole rows, so a thread's even share is the same rows in every pass
  for (int p = 0; fuse && p < *pass_count; ++p)
    for (int k = 0; k < passes[p].count; ++k) EXPECT_GE(passes[p].run, passes[p].colour[k].nc) << "pass " << p;
  cloth::ClothState s{};
  s.x = j.x.data();
  for (int p = 0; p < *pass_count; ++p) cloth::SolvePass<CpuBackend>(j.cloth.Config(), s, passes[p], 0);
  return j.x;
}

// The reference: every colour in order, its constraints one after another on one thread, with
// the scalar constraint functions (a colour's constraints share no particle, so their order
// within it does not matter).
std::vector<Vec3> SolveSequentially(const Scene& scene) {
  Jittered j(scene);
  const ClothConfig& g = j.cloth.Config();
  Vec3* x = j.x.data();
  for (int k = 0; k < j.colour_count; ++k) {
    const cloth::EdgeColour& e = j.colours[k];
    for (int q = 0; q < e.nr; ++q)
      for (int c = 0; c < e.nc; ++c) {
        int r = e.r0 + q * e.r_step, a = g.Index(e.c0 + c * e.c_step, r);
        if (r == 0)
          cloth::SolveRodDistance(g, x, e, a);
        else
          cloth::SolveFreeDistance(x, a, a + e.dc + e.dr * g.nx, e.rest, e.k);
      }
  }
  return j.x;
}

// The CPU's passes (four consecutive constraints at a time in SSE lanes) against the reference,
// fused and one pass per colour.
TEST(ClothPasses, PassesGiveTheSamePositionsAsEveryConstraintInTurn) {
  for (int columns : {2, 5, 37, 100})
    for (bool rings : {false, true}) {
      Scene scene = CurtainScene(columns, 23);
      scene.curtain.sliding_rings = rings;
      std::vector<Vec3> reference = SolveSequentially(scene);
      for (bool fuse : {true, false}) {
        int passes = 0;
        std::vector<Vec3> x = SolveOnce(scene, fuse, &passes);
        ASSERT_EQ(x.size(), reference.size());
        for (size_t i = 0; i < x.size(); ++i)
          ASSERT_EQ(x[i], reference[i]) << "particle " << i << " columns " << columns << " fused " << fuse;
      }
    }
}

TEST(ClothPasses, FusedPassesGiveTheSamePositionsAsOnePassPerColour) {
  for (bool rings : {false, true}) {
    Scene scene = CurtainScene(37, 23);
    scene.curtain.sliding_rings = rings;
    int fused_passes = 0, colour_passes = 0;
    std::vector<Vec3> fused = SolveOnce(scene, true, &fused_passes);
    std::vector<Vec3> by_colour = SolveOnce(scene, false, &colour_passes);
    EXPECT_EQ(fused_passes, 12);
    EXPECT_EQ(colour_passes, 16);
    ASSERT_EQ(fused.size(), by_colour.size());
    for (size_t i = 0; i < fused.size(); ++i)
      ASSERT_EQ(fused[i], by_colour[i]) << "particle " << i << " rings " << rings;
  }
}

// Whole steps (aerodynamics, predict, constraints, tethers, colliders, rings): the CPU's fused
// schedule, with predict inside the first pass, against the GPU's, run on the CPU.
TEST(ClothPasses, FusedStepsGiveTheSamePositionsAsTheGpuSchedule) {
  for (int rows : {2, 3, 23})
    for (bool rings : {false, true}) {
      Scene scene = CurtainScene(37, rows);
      scene.curtain.sliding_rings = rings;
      scene.curtain.tethers = true;
      scene.wind.speed = 3;
      scene.wind.gust_strength = 0.5f;
      Collider box;
      box.type = Collider::kBox;
      box.lo = scene.curtain.rod_start + Vec3(0.3f, -0.6f * scene.curtain.height, -0.2f);
      box.hi = box.lo + Vec3(0.4f, 0.3f, 0.3f);
      scene.colliders.push_back(box);
      ClothSimulation<CpuBackend> fused, by_colour;
      fused.Init(scene);
      by_colour.Init(scene);
      fused.SetFusedPasses(true);
      by_colour.SetFusedPasses(false);
      fused.Step(0.5f);
      by_colour.Step(0.5f);
      std::vector<Vec3> a = fused.Positions(), b = by_colour.Positions();
      ASSERT_EQ(a.size(), b.size());
      for (size_t i = 0; i < a.size(); ++i)
        ASSERT_EQ(a[i], b[i]) << "particle " << i << " rows " << rows << " rings " << rings;
    }
}

// The CPU's finish (four particles at a time in SSE lanes, LaneFinishRow) against FinishParticle
// one by one, on positions jittered far enough that tethers pull, colliders hold some particles
// (a box and a sphere), the wall and the floor clamp others (both counted); one particle NaN. Positions and
// velocities bit for bit.
TEST(ClothPasses, FinishInLanesGivesTheScalarPositionsAndVelocities) {
  for (int columns : {3, 4, 37, 100})
    for (bool tethers : {true, false}) {
      Scene scene = CurtainScene(columns, 23);
      scene.curtain.tethers = tethers;
      scene.curtain.rod_start.y = scene.curtain.height;  // the bottom row at rest on the floor
      Jittered j(scene);
      ClothConfig g = j.cloth.Config();
      Rng rng(11);
      for (size_t i = size_t(g.nx); i < j.x.size(); ++i)
        j.x[i] = j.x[i] + Vec3(0, 0, rng.Uniform() - 0.8f) * (4 * g.dx) + Vec3(0, -0.3f * rng.Uniform(), 0);
      if (j.x.size() > size_t(2 * g.nx)) j.x[size_t(2 * g.nx) + 1].y = std::nanf("");
      std::vector<Vec3> x_prev(j.x.size());
      for (Vec3& p : x_prev) p = Vec3(rng.Uniform(), rng.Uniform(), rng.Uniform());
      Vec3 middle = j.x[j.x.size() / 2];
      Collider box, sphere;
      box.type = Collider::kBox;
      box.lo = middle - Vec3(0.2f, 0.3f, 0.3f);
      box.hi = middle + Vec3(0.1f, 0.2f, 0.3f);
      sphere.type = Collider::kSphere;
      sphere.center = j.x[j.x.size() - 2];
      sphere.radius = 0.25f;
      std::vector<Collider> colliders = {box, sphere};
      for (const Collider& k : colliders) {
        int inside = 0;
        for (const Vec3& p : j.x) inside += std::isfinite(p.y) && !(cloth::PushOut(k, p) == p);
        EXPECT_GT(inside, 0) << "each collider holds some particles, columns " << columns;
      }
      g.collider_count = 2;
      g.wall_z = j.x[0].z - 0.5f * g.dx;
      std::vector<Vec3> lanes_x = j.x, lanes_v(j.x.size()), scalar_x = j.x, scalar_v(j.x.size());
      cloth::ClothState s{};
      s.x_prev = x_prev.data();
      s.colliders = colliders.data();
      s.h = 1.0f / 1200;
      s.inv_h = 1200;
      s.keep = 0.99f;
      s.x = lanes_x.data();
      s.v = lanes_v.data();
      for (int r = 0; r < g.ny; ++r) cloth::LaneFinishRow(g, s, r);
      s.x = scalar_x.data();
      s.v = scalar_v.data();
      int moved = 0, at_wall = 0, on_floor = 0;
      for (int r = 0; r < g.ny; ++r)
        for (int c = 0; c < g.nx; ++c) {
          Vec3& p = scalar_x[size_t(g.Index(c, r))];
          Vec3 before = p;
          cloth::FinishParticle(g, s, g.Index(c, r), c, r);
          moved += !(p == before);
          at_wall += p.z == g.wall_z + kClothMargin;
          on_floor += p.y == kClothMargin;
        }
      EXPECT_GT(moved, g.nx) << "the finish moves particles";
      EXPECT_GT(at_wall, 0) << "the wall clamps some";
      EXPECT_GT(on_floor, 0) << "the floor clamps some";
      for (size_t i = 0; i < j.x.size(); ++i) {
        // Bit for bit, NaN included
        ASSERT_EQ(std::memcmp(&lanes_x[i], &scalar_x[i], sizeof(Vec3)), 0)
            << "particle " << i << " columns " << columns;
        ASSERT_EQ(std::memcmp(&lanes_v[i], &scalar_v[i], sizeof(Vec3)), 0)
            << "velocity " << i << " columns " << columns;
      }
    }
}

// The CPU's aerodynamic forces (four cells at a time in SSE lanes, LaneCellForcesRow) against
// CellForces one cell at a time, on jittered particles with random velocities in a gusty wind, a
// cell at rest in still air and a collapsed cell among them. Bit for bit.
TEST(ClothPasses, AerodynamicForcesInLanesGiveTheScalarForces) {
  for (int columns : {2, 5, 6, 37, 100}) {
    Scene scene = CurtainScene(columns, 9);
    scene.wind.speed = 3;
    Jittered j(scene);
    ClothConfig g = j.cloth.Config();
    Rng rng(5);
    std::vector<Vec3> v(j.x.size());
    // (not powers of two apart: their sums round, so the order of a sum shows)
    for (Vec3& u : v) u = Vec3(rng.Uniform() - 0.5f, rng.Uniform() - 0.5f, rng.Uniform() - 0.5f) * 4.1f;
    std::vector<float> air_speed(size_t(g.nx - 1));
    for (float& a : air_speed) a = 3 * rng.Uniform();
    air_speed[0] = 0;  // cell (0, 1) at rest in still air
    for (int k : {0, 1}) v[size_t(g.Index(0, 1 + k))] = v[size_t(g.Index(1, 1 + k))] = Vec3(0.0f);
    j.x[size_t(g.Index(1, 3))] = j.x[size_t(g.Index(0, 3))];  // cell (0, 3) folded onto a line
    j.x[size_t(g.Index(0, 4))] = j.x[size_t(g.Index(0, 3))];
    size_t triangles = 2 * size_t(g.nx - 1) * size_t(g.ny - 1);
    std::vector<Vec3> lanes(triangles, Vec3(7.0f)), scalar(triangles, Vec3(-7.0f));
    for (int r = 0; r < g.ny - 1; ++r) {
      cloth::LaneCellForcesRow(g, j.x.data(), v.data(), air_speed.data(), lanes.data(), r);
      for (int c = 0; c < g.nx - 1; ++c)
        cloth::CellForces(g, j.x.data(), v.data(), air_speed.data(), scalar.data(), c, r);
    }
    int zero = 0;
    for (size_t t = 0; t < triangles; ++t) {
      ASSERT_EQ(std::memcmp(&lanes[t], &scalar[t], sizeof(Vec3)), 0) << "triangle " << t << " columns " << columns;
      zero += scalar[t] == Vec3(0.0f);
    }
    EXPECT_GE(zero, 2) << "the still and the collapsed cells exert nothing";
    EXPECT_LT(zero, int(triangles) / 2);
  }
}

}  // namespace
}  // namespace sheer
