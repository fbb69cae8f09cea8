// Closed-form checks of the tracer: direct light on a Lambert plane, light through an open-weave
// sheet, the Fresnel split at a glass slab, and a deterministic image.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "base/parallel.h"
#include "bsdf/params.h"
#include "kdtree/synthetic.h"
#include "render/renderer.h"
#include "render/tracer_impl.h"

namespace sheer {
namespace {

uint32_t AddMaterial(Scene* scene, const std::string& name, const Material& m) {
  uint32_t id = scene->MaterialIndex(name);
  scene->materials[id] = m;
  return id;
}

// A planar quad a b c d, facing the side the right-hand rule of a b c gives.
void AddQuad(Scene* scene, Vec3 a, Vec3 b, Vec3 c, Vec3 d, uint32_t material) {
  Vec3 n = Normalize(Cross(b - a, c - a));
  scene->triangles.push_back(a, b, c, n, n, n, material);
  scene->triangles.push_back(a, c, d, n, n, n, material);
}

// A square in the plane y = height, normal +y, half-size h.
void AddFloor(Scene* scene, float height, float h, uint32_t material) {
  AddQuad(scene, Vec3(-h, height, -h), Vec3(-h, height, h), Vec3(h, height, h), Vec3(h, height, -h), material);
}

Image Render(const Scene& scene) {
  std::unique_ptr<Renderer> renderer = MakeRenderer(BackendKind::kCpu, scene);
  Image image;
  renderer->Render(scene.camera, &image);
  EXPECT_EQ(renderer->Timings().nonfinite_pixels, 0u);
  return image;
}

// The pinhole camera ray through the centre of pixel (x, y).
Vec3 CameraDirection(const Scene& scene, int x, int y) {
  const Camera& c = scene.camera;
  Vec3 forward = Normalize(c.target - c.position);
  Vec3 right = Normalize(Cross(forward, c.up));
  Vec3 up = Cross(right, forward);
  float tan_half = std::tan(0.5f * c.fov_y * kPi / 180.0f);
  float aspect = float(scene.render.width) / float(scene.render.height);
  float sx = (2 * (x + 0.5f) / scene.render.width - 1) * aspect * tan_half;
  float sy = (1 - 2 * (y + 0.5f) / scene.render.height) * tan_half;
  return Normalize(forward + right * sx + up * sy);
}

// Where the ray through pixel (x, y) meets the plane y = height.
Vec3 PointOnPlane(const Scene& scene, int x, int y, float height) {
  Vec3 d = CameraDirection(scene, x, y);
  float t = (height - scene.camera.position.y) / d.y;
  return scene.camera.position + d * t;
}

Scene LookingDown(float camera_height, int size) {
  Scene scene;
  scene.ambient = Vec3(0.0f);
  scene.camera.position = Vec3(0, camera_height, 0);
  scene.camera.target = Vec3(0, 0, 0);
  scene.camera.up = Vec3(0, 0, -1);
  scene.camera.fov_y = 70;
  scene.render.width = size;
  scene.render.height = size;
  return scene;
}

TEST(Tracer, LambertPlaneMatchesClosedForm) {
  Scene scene = LookingDown(3.0f, 24);
  Material lambert;
  lambert.color = Vec3(0.2f, 0.5f, 0.8f);
  AddFloor(&scene, 0, 100, AddMaterial(&scene, "floor", lambert));
  PointLight light;
  light.position = Vec3(0.7f, 2.0f, -0.4f);
  light.intensity = Vec3(10, 20, 30);
  scene.lights.push_back(light);
  Image image = Render(scene);

  // E = I cos / r^2, L = albedo / pi * E
  for (int y = 0; y < 24; y += 5) {
    for (int x = 0; x < 24; x += 5) {
      Vec3 p = PointOnPlane(scene, x, y, 0);
      Vec3 to_light = light.position - p;
      float r2 = LengthSquared(to_light);
      float cosine = to_light.y / std::sqrt(r2);
      Vec3 expected = lambert.color * kInvPi * light.intensity * cosine / r2;
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(image.At(x, y)[c], expected[c], 2e-4f * expected[c] + 1e-6f) << "pixel " << x << "," << y;
    }
  }
}

// A floor seen from below a woven sheet, with the light above the sheet: the sheet's direct
// transmission (openness, through-yarn) scales the floor's light.
struct SheetScene {
  Scene scene;
  PointLight light;
  uint32_t floor = 0;
};

SheetScene FloorUnderLight() {
  SheetScene s;
  s.scene = LookingDown(0.5f, 20);
  Material lambert;
  lambert.color = Vec3(0.6f);
  s.floor = AddMaterial(&s.scene, "floor", lambert);
  AddFloor(&s.scene, 0, 100, s.floor);
  s.light.position = Vec3(0.3f, 3.0f, 0.2f);
  s.light.intensity = Vec3(50);
  s.scene.lights.push_back(s.light);
  return s;
}

void AddSheet(Scene* scene, float k_t, Vec3 tb0) {
  Material voile = DefaultVoile();
  ASSERT_EQ(SetMaterialParameter(&voile, "k_t", {k_t}), "");
  ASSERT_EQ(SetMaterialParameter(&voile, "thickness_ratio", {0}), "");
  ASSERT_EQ(SetMaterialParameter(&voile, "tb0", {tb0.x, tb0.y, tb0.z}), "");
  AddFloor(scene, 1.0f, 100, AddMaterial(scene, "voile", voile));
}

TEST(Tracer, OpenWeaveSheetPassesKtOfTheLight) {
  SheetScene open = FloorUnderLight();
  Image without = Render(open.scene);
  SheetScene covered = FloorUnderLight();
  AddSheet(&covered.scene, 0.3f, Vec3(0.0f));
  Image with = Render(covered.scene);
  for (size_t i = 0; i < with.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      ASSERT_GT(without.pixels[i][c], 0);
      EXPECT_NEAR(with.pixels[i][c] / without.pixels[i][c], 0.3f, 1e-4f) << "pixel " << i;
    }
}

TEST(Tracer, ThroughYarnLightIsColouredAndThinsWithObliqueness) {
  SheetScene open = FloorUnderLight();
  Image without = Render(open.scene);
  SheetScene covered = FloorUnderLight();
  Vec3 tb0(0.8f, 0.5f, 0.2f);
  AddSheet(&covered.scene, 0.25f, tb0);
  Image with = Render(covered.scene);
  // Td(w) = O + (1 - O) Tb0^(1 / |cos|), O = k_t where the yarns have no thickness
  for (int y = 0; y < 20; y += 3) {
    for (int x = 0; x < 20; x += 3) {
      Vec3 p = PointOnPlane(open.scene, x, y, 0);
      Vec3 w = Normalize(open.light.position - p);
      for (int c = 0; c < 3; ++c) {
        float expected = 0.25f + 0.75f * std::pow(tb0[c], 1 / w.y);
        EXPECT_NEAR(with.At(x, y)[c] / without.At(x, y)[c], expected, 1e-4f) << "pixel " << x << "," << y;
      }
    }
  }
}

float FresnelDielectricReference(float cos_i, float eta) {
  float sin_t2 = (1 - cos_i * cos_i) / (eta * eta);
  float cos_t = std::sqrt(1 - sin_t2);
  float rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  float rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  return 0.5f * (rs * rs + rp * rp);
}

TEST(Tracer, GlassSlabSplitsLightByFresnel) {
  // The camera looks at a pane at 45 degrees; a red emitter lies where the reflection goes, a blue
  // one where the transmitted ray leaves the pane. Depth 2: reflection, and in and out of the pane.
  Scene scene;
  scene.ambient = Vec3(0.0f);
  scene.render.width = scene.render.height = 15;
  scene.render.trace_depth = 2;
  scene.camera.position = Vec3(0, -2, 2);
  scene.camera.target = Vec3(0, 0, 0);
  scene.camera.up = Vec3(0, 1, 0);
  scene.camera.fov_y = 5;
  Material glass;
  glass.type = MaterialType::kGlass;
  glass.color = Vec3(1.0f);
  glass.ior = 1.5f;
  uint32_t pane = AddMaterial(&scene, "glass", glass);
  float h = 10;
  AddQuad(&scene, Vec3(-h, -h, 0), Vec3(h, -h, 0), Vec3(h, h, 0), Vec3(-h, h, 0), pane);
  AddQuad(&scene, Vec3(-h, -h, -0.02f), Vec3(-h, h, -0.02f), Vec3(h, h, -0.02f), Vec3(h, -h, -0.02f), pane);
  Material red, blue;
  red.color = blue.color = Vec3(0.0f);
  red.emission = Vec3(1, 0, 0);
  blue.emission = Vec3(0, 0, 1);
  float y = 3;
  AddQuad(&scene, Vec3(-h, y, 0), Vec3(h, y, 0), Vec3(h, y, 2 * h), Vec3(-h, y, 2 * h),
          AddMaterial(&scene, "red", red));
  AddQuad(&scene, Vec3(-h, y, -2 * h), Vec3(h, y, -2 * h), Vec3(h, y, 0), Vec3(-h, y, 0),
          AddMaterial(&scene, "blue", blue));
  Image image = Render(scene);

  float f = FresnelDielectricReference(std::sqrt(0.5f), 1.5f);
  Vec3 centre = image.At(7, 7);
  EXPECT_NEAR(centre.x, f, 1e-4f);
  EXPECT_NEAR(centre.y, 0, 1e-6f);
  EXPECT_NEAR(centre.z, (1 - f) * (1 - f), 1e-4f);
}

TEST(Tracer, SecondaryRaysStopAtTheTraceDepth) {
  // Two glowing mirrors facing each other: every level adds the emission once more, weighted by
  // the reflectance so far, so the pixel is 1 + 1/2 + ... + 1/2^depth.
  Scene scene;
  scene.ambient = Vec3(0.0f);
  scene.render.width = scene.render.height = 9;
  scene.camera.position = Vec3(0, 0.5f, 0);
  scene.camera.target = Vec3(0, 0, 0);
  scene.camera.up = Vec3(0, 0, -1);
  scene.camera.fov_y = 2;
  Material mirror;
  mirror.type = MaterialType::kMirror;
  mirror.color = Vec3(0.5f);
  mirror.emission = Vec3(1.0f);
  uint32_t id = AddMaterial(&scene, "mirror", mirror);
  AddFloor(&scene, 0, 10, id);
  AddQuad(&scene, Vec3(-10, 1, -10), Vec3(10, 1, -10), Vec3(10, 1, 10), Vec3(-10, 1, 10), id);
  for (int depth = 0; depth <= 4; ++depth) {
    scene.render.trace_depth = depth;
    Image image = Render(scene);
    float expected = 2 - std::pow(0.5f, float(depth));
    EXPECT_NEAR(image.At(4, 4).x, expected, 1e-5f) << "depth " << depth;
  }
}

// The camera rays' order: every pixel of a tile once, for any width and any tile, and an aligned
// run of 64, 16 or 4 rays inside a whole band is an 8 x 8, 4 x 4 or 2 x 2 square of the image.
TEST(Tracer, CameraOrderCoversEveryPixelOnceInSquares) {
  for (uint32_t width : {1u, 7u, 8u, 20u, 44u, 320u})
    for (uint32_t first : {0u, 5u, 8 * width, 8 * width + 3})
      for (uint32_t count : {1u, 64u, 8 * width, 24 * width + 11, 1000u}) {
        CameraOrder order = MakeCameraOrder(width, first, count);
        std::vector<int> seen(count, 0);
        for (uint32_t i = 0; i < count; ++i) {
          uint32_t p = order.Pixel(i);
          ASSERT_TRUE(p >= first && p < first + count) << "width " << width << " first " << first << " ray " << i;
          seen[p - first]++;
        }
        for (uint32_t k = 0; k < count; ++k)
          ASSERT_EQ(seen[k], 1) << "width " << width << " first " << first << " count " << count << " pixel " << k;
      }
  CameraOrder order = MakeCameraOrder(320, 0, 320 * 320);
  uint32_t block = 8 * 320 * 3 + 64 * 5;  // the sixth block of the fourth band: x 40..47, y 24..31
  for (uint32_t side : {8u, 4u, 2u})
    for (uint32_t run = 0; run < 64; run += side * side) {
      uint32_t x0 = ~0u, y0 = ~0u, x1 = 0, y1 = 0;
      for (uint32_t i = run; i < run + side * side; ++i) {
        uint32_t p = order.Pixel(block + i);
        x0 = std::min(x0, p % 320);
        x1 = std::max(x1, p % 320);
        y0 = std::min(y0, p / 320);
        y1 = std::max(y1, p / 320);
      }
      EXPECT_EQ(x1 - x0 + 1, side) << "rays " << run << " to " << run + side * side;
      EXPECT_EQ(y1 - y0 + 1, side) << "rays " << run << " to " << run + side * side;
      EXPECT_TRUE(x0 >= 40 && x1 < 48 && y0 >= 24 && y1 < 32) << "rays " << run << " leave the block";
    }
}

// The camera level's packets: over several scatter blocks, a short packet at the end and a
// packet with one ray from elsewhere (traced one by one), every ray gets IntersectClosest's hit;
// and a batch's distances, bounded or not, are IntersectClosest's.
TEST(Tracer, CameraPacketsGiveEveryRayItsOwnHit) {
  Triangles t = SyntheticScene("soup");
  AddGrid(&t, Vec3(-2, -2, -1), Vec3(4, 0, 0), Vec3(0, 4, 0), 32, 32);
  TriangleBuffers<CpuBackend> buffers;
  buffers.Upload(t);
  KdTree<CpuBackend> tree;
  ZhouBuilder<CpuBackend> builder;
  builder.Build(buffers.View(), &tree);
  thrust::host_vector<LeafTriangle> leaf_tris(buffers.View().count);
  PackTriangles<CpuBackend>(buffers.View(), Data(leaf_tris));
  PackedLeafTriangles leaves{tree.View().indices, Data(leaf_tris)};
  const uint32_t width = 61, height = 47, n = width * height;  // 2867 rays: three blocks, a short packet
  std::vector<Vec3> origin(n, Vec3(0.1f, 0.2f, 4.0f)), direction(n);
  for (uint32_t i = 0; i < n; ++i)
    direction[i] =
        Normalize(Vec3((float(i % width) / width - 0.5f) * 0.9f, (float(i / width) / height - 0.5f) * 0.9f, -1));
  origin[1030] = Vec3(0.1f, 0.25f, 4.0f);
  std::vector<Hit> hit(n);
  TraceSharedOriginPackets(tree.View(), leaves, 0, n, origin.data(), direction.data(), hit.data());
  int hits = 0;
  for (uint32_t i = 0; i < n; ++i) {
    Hit single;
    IntersectClosest(tree.View(), leaves, Ray{origin[i], direction[i]}, 0.0f, kInfinity, &single);
    ASSERT_EQ(hit[i].tri, single.tri) << "ray " << i;
    ASSERT_EQ(hit[i].t, single.t) << "ray " << i;
    ASSERT_EQ(hit[i].u, single.u) << "ray " << i;
    ASSERT_EQ(hit[i].v, single.v) << "ray " << i;
    hits += single.tri != kNoTriangle;
  }
  EXPECT_GT(hits, int(n) / 2);
  // The same rays as a batch of distances, some of them bounded (those go one by one)
  std::vector<float> tmax(n, kInfinity), distance(n);
  for (uint32_t i = 0; i < n; i += 7) tmax[i] = 4.5f;
  TraceDistancesInPackets(tree.View(), leaves, n, origin.data(), direction.data(), tmax.data(), distance.data());
  for (uint32_t i = 0; i < n; ++i) {
    Hit single;
    bool found = IntersectClosest(tree.View(), leaves, Ray{origin[i], direction[i]}, 0.0f, tmax[i], &single);
    ASSERT_EQ(distance[i], found ? single.t : kInfinity) << "ray " << i;
  }
}

TEST(Tracer, ImageIsTheSameForAnyThreadCountAndRun) {
  SheetScene s = FloorUnderLight();
  AddSheet(&s.scene, 0.3f, Vec3(0.5f));
  s.scene.render.width = 40;
  s.scene.render.height = 30;
  int threads = ThreadCount();
  SetThreadCount(1);
  Image one = Render(s.scene);
  SetThreadCount(2);
  Image two = Render(s.scene);
  Image again = Render(s.scene);
  SetThreadCount(threads);
  ASSERT_EQ(one.pixels.size(), two.pixels.size());
  for (size_t i = 0; i < one.pixels.size(); ++i) {
    ASSERT_EQ(one.pixels[i], two.pixels[i]) << "pixel " << i;
    ASSERT_EQ(two.pixels[i], again.pixels[i]) << "pixel " << i;
  }
}

}  // namespace
}  // namespace sheer
