// The renderer's live edits, as the viewer uses them: a material or the wind changes the next
// frame without restarting the cloth.
#include <gtest/gtest.h>

#include "base/error.h"
#include "render/renderer.h"
#include "scene/load.h"
#include "test_support.h"

namespace sheer {
namespace {

Scene SmallDefaultScene() {
  Scene scene = LoadScene(std::string(SHEER_SOURCE_DIR) + "/scenes/default.json");
  scene.render.width = 48;
  scene.render.height = 48;
  return scene;
}

float MeanAbsoluteDifference(const Image& a, const Image& b) {
  double sum = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) sum += MaxComponent(Abs(a.pixels[i] - b.pixels[i]));
  return float(sum / double(a.pixels.size()));
}

TEST(Renderer, MaterialEditReachesTheNextRenderAndUndoes) {
  Scene scene = SmallDefaultScene();
  std::unique_ptr<Renderer> renderer = MakeRenderer(BackendKind::kCpu, scene);
  renderer->Step(0.2f);
  Image before, edited, restored;
  renderer->Render(scene.camera, &before);
  uint32_t curtain = scene.curtain.material;
  Material red = scene.materials[curtain];
  red.color = Vec3(0.9f, 0.05f, 0.05f);
  renderer->SetMaterial(curtain, red);
  renderer->Render(scene.camera, &edited);
  EXPECT_GT(MeanAbsoluteDifference(before, edited), 1e-3f) << "the curtain's colour shows in the image";
  renderer->SetMaterial(curtain, scene.materials[curtain]);
  renderer->Render(scene.camera, &restored);
  EXPECT_EQ(MeanAbsoluteDifference(before, restored), 0.0f) << "same material, same tree: the same image";
  EXPECT_THROW(renderer->SetMaterial(uint32_t(scene.materials.size()), red), Error);
}

TEST(Renderer, WindEditKeepsTheCurtainAndMovesItFromTheNextStep) {
  Scene scene = SmallDefaultScene();
  scene.curtain.columns = 32;
  scene.curtain.rows = 24;
  scene.wind.speed = 0;
  std::unique_ptr<Renderer> still = MakeRenderer(BackendKind::kCpu, scene);
  std::unique_ptr<Renderer> windy = MakeRenderer(BackendKind::kCpu, scene);
  still->Step(0.3f);
  windy->Step(0.3f);
  windy->SetWindSpeed(4.0f);
  Image a, b;
  still->Render(scene.camera, &a);
  windy->Render(scene.camera, &b);
  EXPECT_EQ(MeanAbsoluteDifference(a, b), 0.0f) << "a new wind does not restart or move the curtain at once";
  still->Step(0.5f);
  windy->Step(0.5f);
  still->Render(scene.camera, &a);
  windy->Render(scene.camera, &b);
  EXPECT_GT(MeanAbsoluteDifference(a, b), 1e-3f) << "the stronger wind moves the curtain";
}

TEST(Renderer, TreeCopyHasTheBuiltNodesAndBounds) {
  Scene scene = SmallDefaultScene();
  std::unique_ptr<Renderer> renderer = MakeRenderer(BackendKind::kCpu, scene);
  std::vector<KdNode> nodes;
  Aabb bounds;
  renderer->CopyTree(&nodes, &bounds);
  EXPECT_EQ(nodes.size(), renderer->Timings().kd_nodes);
  EXPECT_GT(nodes.size(), 1u);
  Triangles tris = renderer->CopyTriangles();
  ASSERT_EQ(tris.size(), renderer->TriangleCount());
  for (size_t i = 0; i < tris.size(); ++i)
    for (Vec3 p : {tris.p0[i], tris.p1[i], tris.p2[i]})
      ASSERT_TRUE(p.x >= bounds.lo.x && p.y >= bounds.lo.y && p.z >= bounds.lo.z && p.x <= bounds.hi.x &&
                  p.y <= bounds.hi.y && p.z <= bounds.hi.z)
          << "triangle " << i;
}

}  // namespace
}  // namespace sheer
