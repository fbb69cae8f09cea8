// The JSON scene format (docs/scene-format.md). Every key is checked: unknown keys, wrong types
// and values outside their range are errors naming the file and the key.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "base/error.h"
#include "bsdf/params.h"
#include "scene/load.h"

namespace sheer {

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

std::string FormatNumber(double v) {
  std::ostringstream s;
  s << std::setprecision(10) << v;
  return s.str();
}

const char* TypeName(const Json& j) {
  switch (j.type()) {
    case Json::value_t::null:
      return "null";
    case Json::value_t::boolean:
      return "a boolean";
    case Json::value_t::string:
      return "a string";
    case Json::value_t::array:
      return "an array";
    case Json::value_t::object:
      return "an object";
    default:
      return "a number";
  }
}

// Reads typed values out of one scene file, naming the file and the key in every error.
class SceneReader {
 public:
  explicit SceneReader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void Fail(const std::string& message) const { throw Error(FileLoc{path_}, message); }

  void CheckKeys(const Json& j, const std::string& where, std::initializer_list<const char*> allowed) const {
    if (!j.is_object())
      Fail((where.empty() ? std::string("the scene") : where) + " must be an object, got " + TypeName(j));
    for (const auto& item : j.items()) {
      bool known = false;
      for (const char* key : allowed) known |= item.key() == key;
      if (known) continue;
      std::string list;
      for (const char* key : allowed) list += std::string(list.empty() ? "" : ", ") + key;
      Fail("unknown key '" + Join(where, item.key()) + "' (expected one of: " + list + ")");
    }
  }

  static std::string Join(const std::string& where, const std::string& key) {
    return where.empty() ? key : where + "." + key;
  }

  double Number(const Json& j, const std::string& name) const {
    if (!j.is_number()) Fail(name + " must be a number, got " + TypeName(j));
    double v = j.get<double>();
    if (!std::isfinite(v)) Fail(name + " must be finite");
    return v;
  }

  // A number in [lo, hi] (open ends where asked).
  float Range(const Json& j, const std::string& name, double lo, double hi, bool lo_open = false,
              bool hi_open = false) const {
    double v = Number(j, name);
    if ((lo_open ? v <= lo : v < lo) || (hi_open ? v >= hi : v > hi))
      Fail(name + " must be in " + (lo_open ? "(" : "[") + FormatNumber(lo) + ", " + FormatNumber(hi) +
           (hi_open ? ")" : "]") + ", got " + FormatNumber(v));
    return float(v);
  }

  int Integer(const Json& j, const std::string& name, int lo, int hi) const {
    double v = Number(j, name);
    if (v != std::floor(v)) Fail(name + " must be an integer, got " + FormatNumber(v));
    if (v < lo || v > hi)
      Fail(name + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + FormatNumber(v));
    return int(v);
  }

  bool Boolean(const Json& j, const std::string& name) const {
    if (!j.is_boolean()) Fail(name + " must be true or false, got " + TypeName(j));
    return j.get<bool>();
  }

  std::string String(const Json& j, const std::string& name) const {
    if (!j.is_string()) Fail(name + " must be a string, got " + TypeName(j));
    return j.get<std::string>();
  }

  Vec3 Vector(const Json& j, const std::string& name) const {
    if (!j.is_array() || j.size() != 3) Fail(name + " must be an array of 3 numbers, got " + Describe(j));
    return Vec3(float(Number(j[0], name + "[0]")), float(Number(j[1], name + "[1]")),
                float(Number(j[2], name + "[2]")));
  }

  // A colour or intensity: one number or three, each >= 0.
  Vec3 Spectrum(const Json& j, const std::string& name) const {
    Vec3 v = j.is_number() ? Vec3(float(Number(j, name))) : Vector(j, name);
    if (MinComponent(v) < 0) Fail(name + " must not be negative");
    return v;
  }

  std::string Describe(const Json& j) const {
    return j.is_array() ? "an array of " + std::to_string(j.size()) : std::string(TypeName(j));
  }

  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

Json ParseJson(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::error_code ec;
  if (!in || fs::is_directory(path, ec)) throw Error(FileLoc{path}, "cannot open scene file");
  std::ostringstream s;
  s << in.rdbuf();
  std::string text = s.str();
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& e) {
    // nlohmann gives a byte offset; report line:column
    size_t byte = std::min<size_t>(e.byte > 0 ? e.byte - 1 : 0, text.size());
    int line = 1, column = 1;
    for (size_t i = 0; i < byte; ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    std::string what = e.what();
    size_t colon = what.find(": ", what.find("parse error"));
    std::string detail = colon == std::string::npos ? what : what.substr(colon + 2);
    throw Error(path + ":" + std::to_string(line) + ":" + std::to_string(column) + ": JSON " + detail);
  } catch (const Json::exception& e) {
    // Numbers beyond a double's range and the like
    std::string what = e.what();
    throw Error(FileLoc{path}, "JSON " + what.substr(what.find(']') + 2));
  }
}

void ReadCamera(const SceneReader& r, const Json& j, Camera* camera) {
  r.CheckKeys(j, "camera", {"position", "target", "up", "fov"});
  if (j.contains("position")) camera->position = r.Vector(j["position"], "camera.position");
  if (j.contains("target")) camera->target = r.Vector(j["target"], "camera.target");
  if (j.contains("up")) camera->up = r.Vector(j["up"], "camera.up");
  if (j.contains("fov")) camera->fov_y = r.Range(j["fov"], "camera.fov", 0, 180, true, true);
  Vec3 view = camera->target - camera->position;
  if (!(LengthSquared(view) > 0)) r.Fail("camera.position and camera.target must differ");
  if (!(LengthSquared(camera->up) > 0)) r.Fail("camera.up must not be zero");
  if (!(Length(Cross(Normalize(view), Normalize(camera->up))) > 1e-4f))
    r.Fail("camera.up must not be parallel to the view direction");
}

void ReadMaterials(const SceneReader& r, const Json& j, Scene* scene) {
  if (!j.is_object()) r.Fail("materials must be an object of named materials, got " + std::string(TypeName(j)));
  for (const auto& item : j.items()) {
    const std::string name = "materials." + item.key();
    const Json& m = item.value();
    if (!m.is_object()) r.Fail(name + " must be an object, got " + std::string(TypeName(m)));
    Material material;
    auto existing = std::find(scene->material_names.begin(), scene->material_names.end(), item.key());
    if (m.contains("type")) {
      std::string type = r.String(m["type"], name + ".type");
      MaterialType t;
      if (!ParseMaterialType(type, &t))
        r.Fail(name + ".type '" + type + "' is not a material type (lambert, glossy, mirror, glass or woven)");
      if (t == MaterialType::kWoven) material = DefaultVoile();
      material.type = t;
    } else if (existing != scene->material_names.end()) {
      material = scene->materials[existing - scene->material_names.begin()];
    } else {
      r.Fail(name + " needs a \"type\" (it overrides no material of the OBJ files)");
    }
    for (const auto& parameter : m.items()) {
      if (parameter.key() == "type") continue;
      const std::string key = name + "." + parameter.key();
      std::vector<float> values;
      const Json& v = parameter.value();
      if (v.is_number()) {
        values.push_back(float(r.Number(v, key)));
      } else if (v.is_array()) {
        for (size_t i = 0; i < v.size(); ++i)
          values.push_back(float(r.Number(v[i], key + "[" + std::to_string(i) + "]")));
      } else {
        r.Fail(key + " must be a number or an array of numbers, got " + std::string(TypeName(v)));
      }
      std::string problem = SetMaterialParameter(&material, parameter.key(), values);
      if (!problem.empty()) r.Fail(name + ": " + problem);
    }
    std::string problem = ValidateMaterial(material);
    if (!problem.empty()) r.Fail(name + ": " + problem);
    scene->materials[scene->MaterialIndex(item.key())] = material;
  }
}

void ReadCurtain(const SceneReader& r, const Json& j, Scene* scene) {
  r.CheckKeys(
      j, "curtain",
      {"columns", "rows", "width", "height", "rod_start", "material", "mass", "stretch_compliance", "bend_compliance",
       "damping", "substeps", "sliding_rings", "tethers", "wall_gap", "drag_coefficient", "lift_coefficient"});
  CurtainDesc& c = scene->curtain;
  c.enabled = true;
  if (j.contains("columns")) c.columns = r.Integer(j["columns"], "curtain.columns", 2, 2048);
  if (j.contains("rows")) c.rows = r.Integer(j["rows"], "curtain.rows", 2, 2048);
  if (j.contains("width")) c.width = r.Range(j["width"], "curtain.width", 0, 100, true);
  if (j.contains("height")) c.height = r.Range(j["height"], "curtain.height", 0, 100, true);
  if (j.contains("rod_start")) c.rod_start = r.Vector(j["rod_start"], "curtain.rod_start");
  if (j.contains("mass")) c.mass = r.Range(j["mass"], "curtain.mass", 0, 100, true);
  if (j.contains("stretch_compliance"))
    c.stretch_compliance = r.Range(j["stretch_compliance"], "curtain.stretch_compliance", 0, 1);
  if (j.contains("bend_compliance")) c.bend_compliance = r.Range(j["bend_compliance"], "curtain.bend_compliance", 0, 1);
  if (j.contains("damping")) c.damping = r.Range(j["damping"], "curtain.damping", 0, 100);
  if (j.contains("substeps")) c.substeps = r.Integer(j["substeps"], "curtain.substeps", 1, 1000);
  if (j.contains("sliding_rings")) c.sliding_rings = r.Boolean(j["sliding_rings"], "curtain.sliding_rings");
  if (j.contains("tethers")) c.tethers = r.Boolean(j["tethers"], "curtain.tethers");
  if (j.contains("wall_gap")) c.wall_gap = r.Range(j["wall_gap"], "curtain.wall_gap", 0, 10);
  if (j.contains("drag_coefficient"))
    c.drag_coefficient = r.Range(j["drag_coefficient"], "curtain.drag_coefficient", 0, 10);
  if (j.contains("lift_coefficient"))
    c.lift_coefficient = r.Range(j["lift_coefficient"], "curtain.lift_coefficient", 0, 10);
  if (j.contains("material")) {
    std::string name = r.String(j["material"], "curtain.material");
    auto it = std::find(scene->material_names.begin(), scene->material_names.end(), name);
    if (it == scene->material_names.end())
      r.Fail("curtain.material '" + name + "' is not defined (define it under \"materials\")");
    c.material = uint32_t(it - scene->material_names.begin());
  } else {
    bool added =
        std::find(scene->material_names.begin(), scene->material_names.end(), "curtain") == scene->material_names.end();
    c.material = scene->MaterialIndex("curtain");
    if (added) scene->materials[c.material] = DefaultVoile();
  }
}

void ReadColliders(const SceneReader& r, const Json& j, Scene* scene) {
  if (!j.is_array()) r.Fail("colliders must be an array, got " + std::string(TypeName(j)));
  for (size_t i = 0; i < j.size(); ++i) {
    const std::string name = "colliders[" + std::to_string(i) + "]";
    const Json& c = j[i];
    if (!c.is_object() || !c.contains("type")) r.Fail(name + " must be an object with a \"type\"");
    std::string type = r.String(c["type"], name + ".type");
    Collider collider;
    if (type == "box") {
      r.CheckKeys(c, name, {"type", "min", "max"});
      if (!c.contains("min") || !c.contains("max")) r.Fail(name + " (box) needs \"min\" and \"max\"");
      collider.type = Collider::kBox;
      collider.lo = r.Vector(c["min"], name + ".min");
      collider.hi = r.Vector(c["max"], name + ".max");
      if (collider.lo.x > collider.hi.x || collider.lo.y > collider.hi.y || collider.lo.z > collider.hi.z)
        r.Fail(name + ".min must not exceed " + name + ".max");
    } else if (type == "sphere") {
      r.CheckKeys(c, name, {"type", "center", "radius"});
      if (!c.contains("center") || !c.contains("radius")) r.Fail(name + " (sphere) needs \"center\" and \"radius\"");
      collider.type = Collider::kSphere;
      collider.center = r.Vector(c["center"], name + ".center");
      collider.radius = r.Range(c["radius"], name + ".radius", 0, 1e6, true);
    } else {
      r.Fail(name + ".type '" + type + "' is not a collider type (box or sphere)");
    }
    scene->colliders.push_back(collider);
  }
}

}  // namespace

Scene LoadJsonScene(const std::string& path) {
  Json root = ParseJson(path);
  SceneReader r(path);
  r.CheckKeys(root, "",
              {"obj", "objs", "camera", "lights", "ambient", "materials", "curtain", "colliders", "wind", "animation",
               "render"});
  Scene scene;
  scene.source = path;

  // Room geometry: OBJ paths relative to the scene file
  std::vector<std::pair<std::string, std::string>> objs;
  if (root.contains("obj") && root.contains("objs")) r.Fail("give either \"obj\" or \"objs\", not both");
  if (root.contains("obj")) objs.push_back({"obj", r.String(root["obj"], "obj")});
  if (root.contains("objs")) {
    const Json& list = root["objs"];
    if (!list.is_array()) r.Fail("objs must be an array of file names, got " + std::string(TypeName(list)));
    for (size_t i = 0; i < list.size(); ++i) {
      std::string key = "objs[" + std::to_string(i) + "]";
      objs.push_back({key, r.String(list[i], key)});
    }
  }
  fs::path dir = fs::path(path).parent_path();
  for (const auto& [key, name] : objs) {
    fs::path file = fs::path(name).is_absolute() ? fs::path(name) : dir / name;
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) r.Fail(key + " '" + name + "' not found (looked for " + file.string() + ")");
    LoadObj(file.string(), &scene);
  }

  if (root.contains("materials")) ReadMaterials(r, root["materials"], &scene);
  if (root.contains("curtain")) ReadCurtain(r, root["curtain"], &scene);
  if (scene.triangles.size() == 0 && !scene.curtain.enabled) r.Fail("nothing to render: no \"obj\" and no \"curtain\"");
  if (root.contains("camera")) ReadCamera(r, root["camera"], &scene.camera);
  if (root.contains("lights")) {
    const Json& lights = root["lights"];
    if (!lights.is_array()) r.Fail("lights must be an array, got " + std::string(TypeName(lights)));
    for (size_t i = 0; i < lights.size(); ++i) {
      const std::string name = "lights[" + std::to_string(i) + "]";
      r.CheckKeys(lights[i], name, {"position", "intensity"});
      if (!lights[i].contains("position")) r.Fail(name + " needs a \"position\"");
      PointLight light;
      light.position = r.Vector(lights[i]["position"], name + ".position");
      if (lights[i].contains("intensity")) light.intensity = r.Spectrum(lights[i]["intensity"], name + ".intensity");
      scene.lights.push_back(light);
    }
  }
  if (root.contains("ambient")) scene.ambient = r.Spectrum(root["ambient"], "ambient");
  if (root.contains("colliders")) ReadColliders(r, root["colliders"], &scene);
  if (root.contains("wind")) {
    const Json& j = root["wind"];
    r.CheckKeys(j, "wind", {"direction", "speed", "gust_strength", "gust_period"});
    WindDesc& w = scene.wind;
    if (j.contains("direction")) {
      w.direction = r.Vector(j["direction"], "wind.direction");
      if (!(LengthSquared(w.direction) > 0)) r.Fail("wind.direction must not be zero");
      w.direction = Normalize(w.direction);
    }
    if (j.contains("speed")) w.speed = r.Range(j["speed"], "wind.speed", 0, 100);
    if (j.contains("gust_strength")) w.gust_strength = r.Range(j["gust_strength"], "wind.gust_strength", 0, 10);
    if (j.contains("gust_period")) w.gust_period = r.Range(j["gust_period"], "wind.gust_period", 0, 3600, true);
  }
  if (root.contains("animation")) {
    const Json& j = root["animation"];
    r.CheckKeys(j, "animation", {"fps", "frames"});
    if (j.contains("fps")) scene.animation.fps = r.Range(j["fps"], "animation.fps", 0, 1000, true);
    if (j.contains("frames")) scene.animation.frames = r.Integer(j["frames"], "animation.frames", 1, 1000000);
  }
  if (root.contains("render")) {
    const Json& j = root["render"];
    r.CheckKeys(j, "render", {"width", "height", "trace_depth"});
    if (j.contains("width")) scene.render.width = r.Integer(j["width"], "render.width", 1, 16384);
    if (j.contains("height")) scene.render.height = r.Integer(j["height"], "render.height", 1, 16384);
    if (j.contains("trace_depth")) scene.render.trace_depth = r.Integer(j["trace_depth"], "render.trace_depth", 0, 64);
  }
  return scene;
}

Scene LoadScene(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".json") return LoadJsonScene(path);
  if (ext == ".obj") return LoadObjScene(path);
  throw Error(FileLoc{path}, "unknown scene file type '" + ext + "' (expected .json or .obj)");
}

}  // namespace sheer
