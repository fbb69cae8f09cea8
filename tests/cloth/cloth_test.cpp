#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "base/error.h"
#include "cloth/cloth.h"

namespace sheer {
namespace {

using Cloth = ClothSimulation<CpuBackend>;

Scene CurtainScene(int columns, int rows, float wind_speed) {
  Scene scene;
  scene.curtain.enabled = true;
  scene.curtain.columns = columns;
  scene.curtain.rows = rows;
  scene.wind.speed = wind_speed;
  return scene;
}

// Relative elongation |length / rest - 1| of every structural edge (along the rod and down).
std::vector<float> EdgeStrains(const Cloth& cloth) {
  const ClothConfig& g = cloth.Config();
  std::vector<Vec3> x = cloth.Positions();
  std::vector<float> strains;
  for (int r = 0; r < g.ny; ++r)
    for (int c = 0; c < g.nx; ++c) {
      if (c + 1 < g.nx) strains.push_back(std::fabs(Length(x[g.Index(c + 1, r)] - x[g.Index(c, r)]) / g.dx - 1));
      if (r + 1 < g.ny) strains.push_back(std::fabs(Length(x[g.Index(c, r + 1)] - x[g.Index(c, r)]) / g.dy - 1));
    }
  return strains;
}

float MeanDisplacementAlong(const Cloth& cloth, Vec3 direction) {
  const ClothConfig& g = cloth.Config();
  std::vector<Vec3> x = cloth.Positions();
  double sum = 0;
  for (int r = 0; r < g.ny; ++r)
    for (int c = 0; c < g.nx; ++c) sum += Dot(x[g.Index(c, r)] - g.RestPosition(c, r), direction);
  return float(sum / x.size());
}

TEST(Cloth, StaysFiniteAndIntactUnderStrongGustyWindFor10000Steps) {
  // Few substeps: the hardest case for stability
  Scene scene = CurtainScene(24, 20, 10.0f);
  scene.curtain.substeps = 5;
  scene.wind.gust_strength = 1.0f;
  scene.wind.gust_period = 0.5f;
  Cloth cloth;
  cloth.Init(scene);
  for (int step = 1; step <= 10000; ++step) {
    cloth.Step(float(kClothStep));
    if (step % 250 != 0) continue;
    for (Vec3 p : cloth.Positions()) ASSERT_TRUE(IsFinite(p)) << "step " << step;
    std::vector<float> strains = EdgeStrains(cloth);
    ASSERT_LT(*std::max_element(strains.begin(), strains.end()), 0.5f) << "torn or exploded at step " << step;
  }
  EXPECT_EQ(cloth.StepCount(), 10000u);
}

TEST(Cloth, PinnedRowStaysExactlyOnTheRod) {
  Scene scene = CurtainScene(30, 24, 6.0f);
  Cloth cloth;
  cloth.Init(scene);
  const ClothConfig& g = cloth.Config();
  for (int step = 0; step < 240; ++step) {
    cloth.Step(float(kClothStep));
    std::vector<Vec3> x = cloth.Positions();
    for (int c = 0; c < g.nx; ++c) ASSERT_EQ(x[c], g.RestPosition(c, 0)) << "column " << c << " step " << step;
  }
  EXPECT_GT(MeanDisplacementAlong(cloth, Vec3(0, 0, 1)), 0.05f) << "the wind should move the rest of the curtain";
}

TEST(Cloth, SlidingRingsStayOnTheRodInOrder) {
  Scene scene = CurtainScene(30, 24, 4.0f);
  scene.curtain.sliding_rings = true;
  scene.wind.direction = Vec3(-1, 0, 0.5f);
  Cloth cloth;
  cloth.Init(scene);
  const ClothConfig& g = cloth.Config();
  float moved = 0;
  for (int step = 0; step < 240; ++step) {
    cloth.Step(float(kClothStep));
    std::vector<Vec3> x = cloth.Positions();
    ASSERT_EQ(x[0], g.rod_start);
    for (int c = 0; c < g.nx; ++c) {
      ASSERT_EQ(x[c].y, g.rod_start.y);
      ASSERT_EQ(x[c].z, g.rod_start.z);
      ASSERT_LE(x[c].x, g.rod_start.x + g.rod_length + 1e-5f);
      if (c > 0) {
        ASSERT_GT(x[c].x - x[c - 1].x, 0.24f * g.dx) << "rings out of order at column " << c;
      }
      moved = std::max(moved, std::fabs(x[c].x - g.RestPosition(c, 0).x));
    }
  }
  EXPECT_GT(moved, 0.5f * g.dx) << "wind along the rod should slide the rings";
}

// The first particle inside any solid, the window wall or the floor; -1 when none.
int FirstPenetration(const std::vector<Vec3>& x, const Scene& scene, float wall_z) {
  for (size_t i = 0; i < x.size(); ++i) {
    Vec3 p = x[i];
    if (p.z < wall_z || p.y < 0) return int(i);
    for (const Collider& k : scene.colliders) {
      if (k.type == Collider::kSphere && Length(p - k.center) < k.radius) return int(i);
      if (k.type == Collider::kBox && p.x > k.lo.x && p.y > k.lo.y && p.z > k.lo.z && p.x < k.hi.x && p.y < k.hi.y &&
          p.z < k.hi.z)
        return int(i);
    }
  }
  return -1;
}

TEST(Cloth, NeverInsideCollidersBehindTheWallOrBelowTheFloor) {
  // Wind into the room onto a sphere and a box, wind toward the window, still air on the floor
  for (float toward : {1.0f, -1.0f, 0.0f}) {
    Scene scene = CurtainScene(24, 26, toward == 0 ? 0.0f : 5.0f);
    scene.curtain.width = 1.2f;
    scene.curtain.height = 1.3f;  // longer than the rod is high: the hem reaches the floor
    scene.curtain.rod_start = Vec3(-0.6f, 1.0f, 0);
    scene.wind.direction = Vec3(0, 0, toward == 0 ? 1.0f : toward);
    scene.wind.gust_strength = 0.8f;
    Collider sphere;
    sphere.type = Collider::kSphere;
    sphere.center = Vec3(0.25f, 0.6f, 0.3f);
    sphere.radius = 0.18f;
    Collider box;
    box.type = Collider::kBox;
    box.lo = Vec3(-0.5f, 0.15f, 0.15f);
    box.hi = Vec3(-0.15f, 0.45f, 0.5f);
    scene.colliders = {sphere, box};
    Cloth cloth;
    cloth.Init(scene);
    float wall_z = scene.curtain.rod_start.z - scene.curtain.wall_gap;
    float lowest = kInfinity, nearest_wall = kInfinity, nearest_sphere = kInfinity;
    for (int step = 0; step < 300; ++step) {
      cloth.Step(float(kClothStep));
      std::vector<Vec3> x = cloth.Positions();
      int i = FirstPenetration(x, scene, wall_z);
      ASSERT_EQ(i, -1) << "particle " << i << " at step " << step << " (wind " << toward << ")";
      for (Vec3 p : x) {
        lowest = std::min(lowest, p.y);
        nearest_wall = std::min(nearest_wall, p.z - wall_z);
        nearest_sphere = std::min(nearest_sphere, Length(p - sphere.center) - sphere.radius);
      }
    }
    if (toward > 0) {
      EXPECT_LT(nearest_sphere, 0.03f) << "wind into the room should press the curtain on the sphere";
    }
    if (toward < 0) {
      EXPECT_LT(nearest_wall, 0.03f) << "wind toward the window should press the curtain on the wall";
    }
    if (toward == 0) {
      EXPECT_LT(lowest, 0.03f) << "the hem should lie on the floor";
    }
  }
}

TEST(Cloth, StretchStaysSmallInABreezeAtDefaultResolution) {
  Scene scene = CurtainScene(100, 64, 1.5f);
  Cloth cloth;
  cloth.Init(scene);
  cloth.Step(2.0f);
  std::vector<float> strains = EdgeStrains(cloth);
  double mean = 0;
  for (float s : strains) mean += s;
  mean /= strains.size();
  std::sort(strains.begin(), strains.end());
  float p99 = strains[size_t(0.99 * (strains.size() - 1))];
  EXPECT_LT(mean, 0.01) << "mean edge strain";
  EXPECT_LT(p99, 0.07f) << "99th percentile edge strain";
  EXPECT_GT(MeanDisplacementAlong(cloth, Vec3(0, 0, 1)), 0.02f) << "a 1.5 m/s breeze should move the curtain";
}

TEST(Cloth, BitIdenticalForOneAndTwoThreads) {
  Scene scene = CurtainScene(30, 24, 3.0f);
  scene.curtain.sliding_rings = true;
  Collider sphere;
  sphere.type = Collider::kSphere;
  sphere.center = Vec3(0, 1.4f, 0.3f);
  sphere.radius = 0.3f;
  scene.colliders = {sphere};
  std::vector<Vec3> results[2];
  int before = ThreadCount();
  for (int threads : {1, 2}) {
    SetThreadCount(threads);
    Cloth cloth;
    cloth.Init(scene);
    cloth.Step(1.0f);
    results[threads - 1] = cloth.Positions();
  }
  SetThreadCount(before);
  ASSERT_EQ(results[0].size(), results[1].size());
  for (size_t i = 0; i < results[0].size(); ++i) ASSERT_EQ(results[0][i], results[1][i]) << "particle " << i;
}

TEST(Cloth, SameMotionAt30And60RenderedFramesPerSecond) {
  Scene scene = CurtainScene(20, 16, 2.0f);
  Cloth at30, at60;
  at30.Init(scene);
  at60.Init(scene);
  for (int frame = 0; frame < 30; ++frame) at30.Step(1.0f / 30);
  for (int frame = 0; frame < 60; ++frame) at60.Step(1.0f / 60);
  EXPECT_EQ(at30.StepCount(), 60u);
  EXPECT_EQ(at60.StepCount(), 60u);
  EXPECT_EQ(at30.Positions(), at60.Positions());
}

TEST(Cloth, BillowsFartherInStrongerWind) {
  float previous = -1;
  for (float speed : {0.0f, 1.0f, 2.0f, 4.0f}) {
    Scene scene = CurtainScene(24, 20, speed);
    Cloth cloth;
    cloth.Init(scene);
    cloth.Step(1.5f);
    float along = MeanDisplacementAlong(cloth, scene.wind.direction);
    if (speed == 0) {
      EXPECT_LT(std::fabs(along), 1e-3f) << "still air: the curtain hangs straight";
    }
    EXPECT_GT(along, previous) << "wind " << speed << " m/s";
    previous = along + 0.01f;
  }
}

TEST(Cloth, NewWindSpeedKeepsTheMotionAndTakesEffectFromTheNextStep) {
  Scene scene = CurtainScene(24, 20, 0.0f);
  Cloth still, windy;
  still.Init(scene);
  windy.Init(scene);
  still.Step(0.5f);
  windy.Step(0.5f);
  windy.SetWindSpeed(3.0f);
  // Nothing restarts: the same particles and clock as the curtain left in still air
  EXPECT_EQ(windy.StepCount(), still.StepCount());
  std::vector<Vec3> a = still.Positions(), b = windy.Positions();
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) ASSERT_EQ(Length(a[i] - b[i]), 0.0f) << "particle " << i;
  still.Step(1.0f);
  windy.Step(1.0f);
  EXPECT_GT(MeanDisplacementAlong(windy, scene.wind.direction),
            MeanDisplacementAlong(still, scene.wind.direction) + 0.02f);
  EXPECT_THROW(windy.SetWindSpeed(-1.0f), Error);
  EXPECT_THROW(windy.SetWindSpeed(std::nanf("")), Error);
}

TEST(Cloth, WrittenNormalsAreUnitAndFaceWithTheirTriangles) {
  Scene scene = CurtainScene(20, 16, 1.5f);
  Cloth cloth;
  cloth.Init(scene);
  const size_t offset = 5;
  TriangleBuffers<CpuBackend> tris;
  for (auto* v : {&tris.p0, &tris.p1, &tris.p2, &tris.n0, &tris.n1, &tris.n2}) v->assign(offset + 1, Vec3(7.0f));
  EXPECT_THROW(cloth.WriteTriangles(&tris, offset, 3), Error) << "buffers too small";
  for (auto* v : {&tris.p0, &tris.p1, &tris.p2, &tris.n0, &tris.n1, &tris.n2})
    v->assign(offset + cloth.TriangleCount(), Vec3(7.0f));
  tris.material.assign(offset + cloth.TriangleCount(), 99);
  EXPECT_EQ(cloth.TriangleCount(), 2u * 19 * 15);
  for (int round = 0; round < 2; ++round) {
    cloth.WriteTriangles(&tris, offset, 3);
    for (size_t i = 0; i < offset; ++i) ASSERT_EQ(tris.p0[i], Vec3(7.0f)) << "wrote before the offset";
    for (size_t t = offset; t < tris.size(); ++t) {
      ASSERT_EQ(tris.material[t], 3u);
      Vec3 ng = Normalize(Cross(tris.p1[t] - tris.p0[t], tris.p2[t] - tris.p0[t]));
      if (round == 0) {
        ASSERT_GT(ng.z, 0.999f) << "at rest the curtain faces +z";
      }
      for (Vec3 n : {Vec3(tris.n0[t]), Vec3(tris.n1[t]), Vec3(tris.n2[t])}) {
        ASSERT_NEAR(Length(n), 1.0f, 1e-5f) << "triangle " << t;
        ASSERT_GT(Dot(n, ng), 0.0f) << "vertex normal against its triangle, triangle " << t;
      }
    }
    cloth.Step(1.0f);
  }
}

TEST(Cloth, SmallestGridSimulatesAndWritesItsTwoTriangles) {
  Scene scene = CurtainScene(2, 2, 3.0f);
  scene.curtain.sliding_rings = true;
  Cloth cloth;
  cloth.Init(scene);
  cloth.Step(1.0f);
  for (Vec3 p : cloth.Positions()) EXPECT_TRUE(IsFinite(p));
  TriangleBuffers<CpuBackend> tris;
  for (auto* v : {&tris.p0, &tris.p1, &tris.p2, &tris.n0, &tris.n1, &tris.n2}) v->assign(2, Vec3(0.0f));
  tris.material.assign(2, 0);
  ASSERT_EQ(cloth.TriangleCount(), 2u);
  cloth.WriteTriangles(&tris, 0, 1);
  for (size_t t = 0; t < 2; ++t) EXPECT_NEAR(Length(tris.n0[t]), 1.0f, 1e-5f);
}

TEST(Cloth, RejectsNonsenseParameters) {
  struct Case {
    const char* expect;
    void (*edit)(Scene*);
  };
  const Case cases[] = {
      {"columns", [](Scene* s) { s->curtain.columns = 1; }},
      {"rows", [](Scene* s) { s->curtain.rows = 4096; }},
      {"mass", [](Scene* s) { s->curtain.mass = -0.1f; }},
      {"stretch_compliance", [](Scene* s) { s->curtain.stretch_compliance = -1; }},
      {"bend_compliance", [](Scene* s) { s->curtain.bend_compliance = NAN; }},
      {"substeps", [](Scene* s) { s->curtain.substeps = 0; }},
      {"substeps", [](Scene* s) { s->curtain.substeps = 201; }},
      {"width", [](Scene* s) { s->curtain.width = 0; }},
      {"wind speed", [](Scene* s) { s->wind.speed = NAN; }},
      {"wind direction", [](Scene* s) { s->wind.direction = Vec3(0.0f); }},
      {"wind direction", [](Scene* s) { s->wind.direction = Vec3(NAN, 0, 1); }},
      {"gust_period", [](Scene* s) { s->wind.gust_period = 0; }},
      {"collider 0",
       [](Scene* s) {
         Collider k;
         k.type = Collider::kSphere;
         k.radius = -1;
         s->colliders = {k};
       }},
  };
  for (const Case& c : cases) {
    Scene scene = CurtainScene(10, 10, 1.0f);
    scene.source = "room.json";
    c.edit(&scene);
    Cloth cloth;
    try {
      cloth.Init(scene);
      ADD_FAILURE() << "accepted a bad " << c.expect;
    } catch (const Error& e) {
      std::string message = e.what();
      EXPECT_NE(message.find(c.expect), std::string::npos) << message;
      EXPECT_EQ(message.rfind("room.json: ", 0), 0u) << message;
    }
  }
  Cloth cloth;
  cloth.Init(CurtainScene(10, 10, 1.0f));
  EXPECT_THROW(cloth.Step(-1.0f), Error);
}

}  // namespace
}  // namespace sheer
