// JSON scene files: every key reaches the Scene, and every mistake is a clear error naming the file.
#include <gtest/gtest.h>

#include "scene_test_util.h"

namespace sheer {
namespace {

using test::Contains;
using test::ErrorOf;
using test::TempDir;
using test::WriteFile;

const char* kRoom =
    "mtllib room.mtl\n"
    "v -2 0 -2\nv 2 0 -2\nv 2 0 2\nv -2 0 2\n"
    "usemtl floor\nf 1 4 3 2\n";

// A folder with room.obj and room.mtl; returns its path.
std::string RoomDir() {
  std::string dir = TempDir();
  WriteFile(dir + "/room.obj", kRoom);
  WriteFile(dir + "/room.mtl", "newmtl floor\nKd 0.5 0.5 0.5\n");
  return dir;
}

// Loads a scene.json with the given text beside the room; returns the error or "".
std::string SceneError(const std::string& json) {
  std::string dir = RoomDir();
  std::string path = WriteFile(dir + "/scene.json", json);
  return ErrorOf([&] { LoadScene(path); });
}

TEST(SceneJson, EveryKeyReachesTheScene) {
  std::string dir = RoomDir();
  std::string path = WriteFile(dir + "/scene.json", R"({
    "obj": "room.obj",
    "camera": {"position": [0, 1.5, 4], "target": [0, 1, 0], "up": [0, 1, 0], "fov": 40},
    "lights": [{"position": [0, 2, -3], "intensity": [20, 18, 15]}, {"position": [1, 1, 1], "intensity": 5}],
    "ambient": 0.1,
    "materials": {"voile": {"type": "woven", "color": [1, 0.9, 0.8], "k_t": 0.25},
                  "floor": {"color": 0.2}},
    "curtain": {"columns": 50, "rows": 40, "width": 1.5, "height": 2.0, "rod_start": [-0.75, 2.3, -1.9],
                "material": "voile", "mass": 0.2, "stretch_compliance": 1e-7, "bend_compliance": 1e-3,
                "damping": 0.1, "substeps": 10, "sliding_rings": true, "tethers": false},
    "colliders": [{"type": "box", "min": [-1, 0, -1], "max": [1, 0.5, 1]},
                  {"type": "sphere", "center": [0, 1, 0], "radius": 0.3}],
    "wind": {"direction": [0, 0, 2], "speed": 2.5, "gust_strength": 0.25, "gust_period": 3},
    "animation": {"fps": 24, "frames": 48},
    "render": {"width": 640, "height": 360, "trace_depth": 6}
  })");
  Scene s = LoadScene(path);
  EXPECT_EQ(s.source, path);
  EXPECT_EQ(s.triangles.size(), 2u);
  EXPECT_EQ(s.camera.position, Vec3(0, 1.5f, 4));
  EXPECT_EQ(s.camera.target, Vec3(0, 1, 0));
  EXPECT_EQ(s.camera.fov_y, 40);
  ASSERT_EQ(s.lights.size(), 2u);
  EXPECT_EQ(s.lights[0].intensity, Vec3(20, 18, 15));
  EXPECT_EQ(s.lights[1].intensity, Vec3(5));
  EXPECT_EQ(s.ambient, Vec3(0.1f));
  const CurtainDesc& c = s.curtain;
  EXPECT_TRUE(c.enabled);
  EXPECT_EQ(c.columns, 50);
  EXPECT_EQ(c.rows, 40);
  EXPECT_EQ(c.width, 1.5f);
  EXPECT_EQ(c.rod_start, Vec3(-0.75f, 2.3f, -1.9f));
  EXPECT_EQ(c.substeps, 10);
  EXPECT_TRUE(c.sliding_rings);
  EXPECT_FALSE(c.tethers);
  EXPECT_EQ(c.stretch_compliance, 1e-7f);
  ASSERT_LT(c.material, s.materials.size());
  EXPECT_EQ(s.material_names[c.material], "voile");
  const Material& voile = s.materials[c.material];
  EXPECT_EQ(voile.type, MaterialType::kWoven);
  EXPECT_EQ(voile.color, Vec3(1, 0.9f, 0.8f));
  EXPECT_NEAR(voile.woven.warp_cover, 0.5f, 1e-6);
  // "floor" without a type tweaks the MTL material of that name
  const Material& floor = s.materials[s.triangles.material[0]];
  EXPECT_EQ(s.material_names[s.triangles.material[0]], "floor");
  EXPECT_EQ(floor.type, MaterialType::kLambert);
  EXPECT_EQ(floor.color, Vec3(0.2f));
  ASSERT_EQ(s.colliders.size(), 2u);
  EXPECT_EQ(s.colliders[0].type, Collider::kBox);
  EXPECT_EQ(s.colliders[0].hi, Vec3(1, 0.5f, 1));
  EXPECT_EQ(s.colliders[1].type, Collider::kSphere);
  EXPECT_EQ(s.colliders[1].radius, 0.3f);
  EXPECT_EQ(s.wind.direction, Vec3(0, 0, 1)) << "normalised";
  EXPECT_EQ(s.wind.speed, 2.5f);
  EXPECT_EQ(s.animation.fps, 24);
  EXPECT_EQ(s.animation.frames, 48);
  EXPECT_EQ(s.render.width, 640);
  EXPECT_EQ(s.render.height, 360);
  EXPECT_EQ(s.render.trace_depth, 6);
}

TEST(SceneJson, DefaultsWhereKeysAreMissing) {
  std::string dir = RoomDir();
  Scene s = LoadScene(WriteFile(dir + "/scene.json", R"({"obj": "room.obj", "curtain": {}})"));
  Scene defaults;
  EXPECT_EQ(s.render.width, defaults.render.width);
  EXPECT_EQ(s.curtain.columns, defaults.curtain.columns);
  EXPECT_TRUE(s.curtain.enabled);
  EXPECT_EQ(s.material_names[s.curtain.material], "curtain");
  EXPECT_EQ(s.materials[s.curtain.material].type, MaterialType::kWoven) << "the default voile";
}

TEST(SceneJson, ObjsListAndMaterialOrderMatters) {
  std::string dir = RoomDir();
  WriteFile(dir + "/box.obj", "v 0 1 0\nv 1 1 0\nv 0 2 0\nf 1 2 3\n");
  Scene s = LoadScene(WriteFile(dir + "/scene.json", R"({"objs": ["room.obj", "box.obj"],
    "materials": {"v": {"type": "woven", "k_t": 0.25, "warp_cover": 0.1}}})"));
  EXPECT_EQ(s.triangles.size(), 3u);
  uint32_t v = 0;
  while (s.material_names[v] != "v") ++v;
  EXPECT_FLOAT_EQ(s.materials[v].woven.warp_cover, 0.1f) << "keys apply in file order";
  EXPECT_FLOAT_EQ(s.materials[v].woven.weft_cover, 0.5f);
}

TEST(SceneJson, BareObjThroughLoadScene) {
  std::string dir = RoomDir();
  Scene s = LoadScene(dir + "/room.obj");
  EXPECT_EQ(s.triangles.size(), 2u);
  EXPECT_EQ(s.lights.size(), 1u);
  EXPECT_TRUE(Contains(ErrorOf([&] { LoadScene(dir + "/room.mtl"); }), "room.mtl: unknown scene file type '.mtl'"));
}

TEST(SceneJsonErrors, MissingFiles) {
  EXPECT_TRUE(Contains(ErrorOf([] { LoadScene(TempDir() + "/nowhere.json"); }), "nowhere.json: cannot open"));
  EXPECT_TRUE(Contains(SceneError(R"({"obj": "rooms.obj"})"), "scene.json: obj 'rooms.obj' not found"));
  EXPECT_TRUE(
      Contains(SceneError(R"({"objs": ["room.obj", "gone.obj"]})"), "scene.json: objs[1] 'gone.obj' not found"));
}

TEST(SceneJsonErrors, SyntaxErrorGivesLineAndColumn) {
  std::string message = SceneError("{\n  \"obj\": \"room.obj\",\n  \"render\": {\"width\": 320,}\n}\n");
  EXPECT_TRUE(Contains(message, "scene.json:3:")) << message;
  EXPECT_TRUE(Contains(SceneError(""), "scene.json:1:"));
  EXPECT_TRUE(Contains(SceneError("{\"obj\": \"room.obj\"\n\n"), "scene.json:"));
  EXPECT_TRUE(Contains(SceneError(std::string("\x89PNG\r\n\x1a\n\0\0", 10)), "scene.json:1:"));
  EXPECT_TRUE(Contains(SceneError(R"({"obj": "room.obj", "render": {"width": 1e400}})"), "scene.json"));
}

TEST(SceneJsonErrors, UnknownKeys) {
  EXPECT_TRUE(Contains(SceneError(R"({"obj": "room.obj", "camra": {}})"), "scene.json: unknown key 'camra'"));
  EXPECT_TRUE(
      Contains(SceneError(R"({"obj": "room.obj", "camera": {"fovv": 30}})"), "scene.json: unknown key 'camera.fovv'"));
  EXPECT_TRUE(
      Contains(SceneError(R"({"obj": "room.obj", "render": {"depth": 3}})"), "scene.json: unknown key 'render.depth'"));
  EXPECT_TRUE(Contains(SceneError(R"({"obj": "room.obj", "materials": {"m": {"type": "woven", "k_tt": 1}}})"),
                       "scene.json: materials.m: unknown material parameter 'k_tt'"));
}

TEST(SceneJsonErrors, WrongTypes) {
  EXPECT_TRUE(Contains(SceneError(R"({"obj": 3})"), "scene.json: obj must be a string, got a number"));
  EXPECT_TRUE(Contains(SceneError(R"({"obj": "room.obj", "render": {"width": "wide"}})"),
                       "scene.json: render.width must be a number, got a string"));
  EXPECT_TRUE(Contains(SceneError(R"({"obj": "room.obj", "camera": {"position": [1, 2]}})"),
                       "scene.json: camera.position must be an array of 3 numbers, got an array of 2"));
  EXPECT_TRUE(Contains(SceneError(R"({"obj": "room.obj", "curtain": {"tethers": 1}})"),
                       "scene.json: curtain.tethers must be true or false"));
  EXPECT_TRUE(Contains(SceneError(R"({"obj": "room.obj", "lights": {"position": [0, 0, 0]}})"),
                       "scene.json: lights must be an array"));
  EXPECT_TRUE(Contains(SceneError(R"([1, 2, 3])"), "scene.json: the scene must be an object"));
  EXPECT_TRUE(Contains(SceneError(R"({"obj": "room.obj", "curtain": {"rows": 10.5}})"),
                       "scene.json: curtain.rows must be an integer, got 10.5"));
}

TEST(SceneJsonErrors, NegativeSizesAndAbsurdValues) {
  EXPECT_TRUE(Contains(SceneError(R"({"obj": "room.obj", "curtain": {"width": -2}})"),
                       "scene.json: curtain.width must be in (0, 100], got -2"));
  EXPECT_TRUE(
      Contains(SceneError(R"({"obj": "room.obj", "colliders": [{"type": "sphere", "center": [0,0,0], "radius": -1}]})"),
               "scene.json: colliders[0].radius must be in (0"));
  EXPECT_TRUE(
      Contains(SceneError(R"({"obj": "room.obj", "colliders": [{"type": "box", "min": [1,1,1], "max": [0,2,2]}]})"),
               "scene.json: colliders[0].min must not exceed colliders[0].max"));
  EXPECT_TRUE(Contains(SceneError(R"({"obj": "room.obj", "lights": [{"position": [0,0,0], "intensity": -1}]})"),
                       "scene.json: lights[0].intensity must not be negative"));
  EXPECT_TRUE(Contains(SceneError(R"({"obj": "room.obj", "camera": {"fov": 180}})"),
                       "scene.json: camera.fov must be in (0, 180), got 180"));
  EXPECT_TRUE(Contains(SceneError(R"({"obj": "room.obj", "camera": {"position": [0,1,0], "target": [0,1,0]}})"),
                       "scene.json: camera.position and camera.target must differ"));
  EXPECT_TRUE(Contains(SceneError(R"({"obj": "room.obj", "wind": {"direction": [0,0,0]}})"),
                       "scene.json: wind.direction must not be zero"));
}

TEST(SceneJsonErrors, RenderLimits) {
  EXPECT_TRUE(Contains(SceneError(R"({"obj": "room.obj", "render": {"width": 0}})"),
                       "scene.json: render.width must be in [1, 16384], got 0"));
  EXPECT_TRUE(Contains(SceneError(R"({"obj": "room.obj", "render": {"width": 100000}})"),
                       "scene.json: render.width must be in [1, 16384], got 100000"));
  EXPECT_TRUE(Contains(SceneError(R"({"obj": "room.obj", "render": {"height": 100000}})"),
                       "scene.json: render.height must be in [1, 16384], got 100000"));
  EXPECT_TRUE(Contains(SceneError(R"({"obj": "room.obj", "render": {"trace_depth": 1000}})"),
                       "scene.json: render.trace_depth must be in [0, 64], got 1000"));
  EXPECT_TRUE(Contains(SceneError(R"({"obj": "room.obj", "render": {"trace_depth": -1}})"),
                       "scene.json: render.trace_depth must be in [0, 64], got -1"));
}

TEST(SceneJsonErrors, CurtainLimits) {
  EXPECT_TRUE(Contains(SceneError(R"({"obj": "room.obj", "curtain": {"columns": 1}})"),
                       "scene.json: curtain.columns must be in [2, 2048], got 1"));
  EXPECT_TRUE(Contains(SceneError(R"({"obj": "room.obj", "curtain": {"rows": 5000}})"),
                       "scene.json: curtain.rows must be in [2, 2048], got 5000"));
  EXPECT_TRUE(Contains(SceneError(R"({"obj": "room.obj", "curtain": {"material": "silk"}})"),
                       "scene.json: curtain.material 'silk' is not defined"));
  EXPECT_TRUE(Contains(SceneError(R"({"obj": "room.obj", "curtain": {"substeps": 0}})"),
                       "scene.json: curtain.substeps must be in [1, 1000], got 0"));
}

TEST(SceneJsonErrors, Materials) {
  EXPECT_TRUE(Contains(SceneError(R"({"obj": "room.obj", "materials": {"m": {"color": 0.5}}})"),
                       "scene.json: materials.m needs a \"type\""));
  EXPECT_TRUE(Contains(SceneError(R"({"obj": "room.obj", "materials": {"m": {"type": "velvet"}}})"),
                       "scene.json: materials.m.type 'velvet' is not a material type"));
  EXPECT_TRUE(Contains(SceneError(R"({"obj": "room.obj", "materials": {"m": {"type": "woven", "roughness": 7}}})"),
                       "scene.json: materials.m: roughness must be in [0.02, 1], got 7"));
  EXPECT_TRUE(Contains(SceneError(R"({"obj": "room.obj", "materials": {"m": {"type": "woven", "color": "red"}}})"),
                       "scene.json: materials.m.color must be a number or an array of numbers, got a string"));
}

TEST(SceneJsonErrors, NothingToRender) { EXPECT_TRUE(Contains(SceneError("{}"), "scene.json: nothing to render")); }

TEST(SceneJsonErrors, ObjErrorsNameTheObj) {
  std::string dir = TempDir();
  WriteFile(dir + "/broken.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3\n");
  std::string path = WriteFile(dir + "/scene.json", R"({"obj": "broken.obj"})");
  EXPECT_TRUE(Contains(ErrorOf([&] { LoadScene(path); }), "broken.obj:3: face index 3 out of range (2 vertices)"));
}

}  // namespace
}  // namespace sheer
