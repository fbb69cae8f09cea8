// OBJ and MTL loading. tinyobjloader reads both files; before it does, a light scan of the text
// checks what it does not (numbers, finite coordinates, face indices in range, binary data) and
// reports `file:line: message`. Faces are triangulated here by ear clipping, not as fans.
#include <tiny_obj_loader.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "base/error.h"
#include "bsdf/params.h"
#include "scene/load.h"
#include "scene/triangulate.h"

namespace sheer {

namespace {

namespace fs = std::filesystem;

constexpr uint32_t kNoMaterial = 0xffffffffu;

// Faces with more corners than this are rejected (ear clipping is quadratic in them).
constexpr int kMaxFaceVertices = 4096;

std::string ReadText(const std::string& path, const std::string& what) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw Error(FileLoc{path}, what + " is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(FileLoc{path}, "cannot open " + what + " (" + std::strerror(errno) + ")");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// One line of a text file, without its ending (\n, \r\n or \r, as tinyobjloader reads them).
struct Line {
  size_t begin = 0, end = 0;  // [begin, end) in the text
  size_t next = 0;            // where the following line starts
  int number = 0;
};

bool NextLine(const std::string& text, Line* line) {
  if (line->next >= text.size()) return false;
  line->begin = line->next;
  size_t i = line->begin;
  while (i < text.size() && text[i] != '\n' && text[i] != '\r') ++i;
  line->end = i;
  if (i < text.size() && text[i] == '\r') ++i;
  if (i < text.size() && text[i] == '\n' && (i == line->end || text[i - 1] == '\r')) ++i;
  line->next = i;
  ++line->number;
  return true;
}

// Control bytes other than whitespace mean the file is not text.
void CheckText(const std::string& text, const std::string& path, const char* kind) {
  int line = 1;
  for (size_t i = 0; i < text.size(); ++i) {
    unsigned char c = text[i];
    if (c == '\n' || (c == '\r' && (i + 1 >= text.size() || text[i + 1] != '\n'))) ++line;
    bool control = c < 0x20 && c != '\t' && c != '\n' && c != '\r' && c != '\v' && c != '\f';
    if (control || c == 0x7f) {
      char byte[8];
      std::snprintf(byte, sizeof(byte), "0x%02x", c);
      throw Error(FileLoc{path, line}, std::string("binary data (byte ") + byte + "), not an " + kind + " text file");
    }
  }
}

std::string Format(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Text of the file as an error message shows it: at most 40 characters.
std::string Shown(const char* b, const char* e) {
  return e - b <= 40 ? std::string(b, e) : std::string(b, b + 37) + "...";
}
std::string Shown(const std::string& s) { return Shown(s.data(), s.data() + s.size()); }

// Splits [begin, end) at spaces and tabs, stopping at a '#' comment.
struct Tokens {
  std::vector<std::pair<const char*, const char*>> items;
  size_t size() const { return items.size(); }
  std::string operator[](size_t i) const { return std::string(items[i].first, items[i].second); }
};

void Tokenize(const char* b, const char* e, Tokens* tokens) {
  tokens->items.clear();
  while (b < e) {
    while (b < e && (*b == ' ' || *b == '\t')) ++b;
    if (b == e || *b == '#') return;
    const char* start = b;
    while (b < e && *b != ' ' && *b != '\t' && *b != '#') ++b;
    tokens->items.push_back({start, b});
  }
}

// Strict decimal number: [+-] digits [. digits] [e [+-] digits]. Sets *finite false for nan/inf.
bool ParseNumber(const char* b, const char* e, float* out, bool* finite) {
  *finite = true;
  const char* p = b;
  if (p < e && (*p == '+' || *p == '-')) ++p;
  std::string word(p, e);
  for (char& c : word) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (word == "nan" || word == "inf" || word == "infinity") {
    *finite = false;
    return true;
  }
  int digits = 0;
  while (p < e && std::isdigit(static_cast<unsigned char>(*p))) ++p, ++digits;
  if (p < e && *p == '.') {
    ++p;
    while (p < e && std::isdigit(static_cast<unsigned char>(*p))) ++p, ++digits;
  }
  if (digits == 0) return false;
  if (p < e && (*p == 'e' || *p == 'E')) {
    ++p;
    if (p < e && (*p == '+' || *p == '-')) ++p;
    int exponent_digits = 0;
    while (p < e && std::isdigit(static_cast<unsigned char>(*p))) ++p, ++exponent_digits;
    if (exponent_digits == 0) return false;
  }
  if (p != e) return false;
  std::string s(b, e);
  *out = std::strtof(s.c_str(), nullptr);
  *finite = std::isfinite(*out);
  return true;
}

// Checks tokens [first, size) as numbers, returning them.
std::vector<float> ReadNumbers(const Tokens& t, size_t first, const FileLoc& loc, const std::string& what) {
  std::vector<float> values;
  for (size_t i = first; i < t.size(); ++i) {
    float v = 0;
    bool finite = true;
    if (!ParseNumber(t.items[i].first, t.items[i].second, &v, &finite))
      throw Error(loc, "bad number '" + Shown(t[i]) + "' in " + what);
    if (!finite) throw Error(loc, "non-finite number '" + Shown(t[i]) + "' in " + what);
    values.push_back(v);
  }
  return values;
}

// The same check without keeping the numbers, for the OBJ's many vertex lines.
void CheckNumbers(const Tokens& t, const std::string& path, int line, const char* what) {
  for (size_t i = 1; i < t.size(); ++i) {
    float v = 0;
    bool finite = true;
    if (!ParseNumber(t.items[i].first, t.items[i].second, &v, &finite) || !finite)
      ReadNumbers(t, 1, FileLoc{path, line}, what);
  }
}

// Checks one index of a face corner against the elements defined so far (negative: relative);
// returns it as a 1-based absolute index.
int64_t CheckIndex(const char* b, const char* e, int64_t count, const char* what, const char* elements,
                   const std::string& path, int line, const std::pair<const char*, const char*>& token) {
  auto loc = [&] { return FileLoc{path, line}; };
  const char* p = b;
  bool negative = p < e && *p == '-';
  if (negative || (p < e && *p == '+')) ++p;
  if (p == e) throw Error(loc(), "bad face vertex '" + Shown(token.first, token.second) + "'");
  int64_t value = 0;
  for (; p < e; ++p) {
    if (!std::isdigit(static_cast<unsigned char>(*p)))
      throw Error(loc(), "bad face vertex '" + Shown(token.first, token.second) + "'");
    value = std::min<int64_t>(value * 10 + (*p - '0'), int64_t(1) << 40);
  }
  if (value == 0) throw Error(loc(), std::string(what) + " 0 is invalid (OBJ indices start at 1)");
  if (value > count)
    throw Error(loc(), std::string(what) + " " + Shown(b, e) + " out of range (" + std::to_string(count) + " " +
                           elements + ")");
  return negative ? count + 1 - value : value;
}

// What the scan of an OBJ file found.
struct ObjScan {
  std::string text;  // the OBJ as tinyobjloader reads it: comments and ignored statements blanked
  std::vector<std::pair<std::string, int>> usemtl;  // material names used, each with its first line
  std::map<std::string, int> mtllib_line;
  size_t degenerate = 0;  // triangles with a repeated vertex, blanked here rather than read
  int ignored = 0;        // statements Sheer does not use (curves, lines, points, ...)
  std::string first_ignored;
  int first_ignored_line = 0;
};

ObjScan ScanObj(const std::string& text, const std::string& path) {
  CheckText(text, path, "OBJ");
  ObjScan scan;
  scan.text = text;
  std::set<std::string> used;
  int64_t v = 0, vt = 0, vn = 0;
  Tokens t;
  Line line;
  while (NextLine(text, &line)) {
    const char* b = text.data() + line.begin;
    const char* e = text.data() + line.end;
    auto loc = [&] { return FileLoc{path, line.number}; };
    Tokenize(b, e, &t);
    // Blank a trailing comment: tinyobjloader reads it as data on face lines
    if (const char* hash = static_cast<const char*>(std::memchr(b, '#', e - b)))
      std::memset(&scan.text[hash - text.data()], ' ', e - hash);
    if (t.size() == 0) continue;
    const std::string key = t[0];
    if (key == "v") {
      if (t.size() < 4) throw Error(loc(), "vertex needs 3 coordinates, got " + std::to_string(t.size() - 1));
      if (t.size() != 4 && t.size() != 5 && t.size() != 7 && t.size() != 8)
        throw Error(loc(), "vertex takes x y z [w] or x y z r g b, got " + std::to_string(t.size() - 1) + " numbers");
      CheckNumbers(t, path, line.number, "vertex");
      ++v;
    } else if (key == "vt") {
      if (t.size() < 2 || t.size() > 4)
        throw Error(loc(), "texture coordinate takes 1 to 3 numbers, got " + std::to_string(t.size() - 1));
      CheckNumbers(t, path, line.number, "texture coordinate");
      ++vt;
    } else if (key == "vn") {
      if (t.size() != 4) throw Error(loc(), "normal needs 3 numbers, got " + std::to_string(t.size() - 1));
      CheckNumbers(t, path, line.number, "normal");
      ++vn;
    } else if (key == "f") {
      int corners = int(t.size()) - 1;
      if (corners < 3) throw Error(loc(), "face needs at least 3 vertices, got " + std::to_string(corners));
      if (corners > kMaxFaceVertices)
        throw Error(loc(), "face has " + std::to_string(corners) + " vertices; at most " +
                               std::to_string(kMaxFaceVertices) + " are supported");
      int64_t first[3] = {0, 0, 0};
      for (size_t i = 1; i < t.size(); ++i) {
        const char* cb = t.items[i].first;
        const char* ce = t.items[i].second;
        if (std::count(cb, ce, '/') > 2) throw Error(loc(), "bad face vertex '" + Shown(t[i]) + "'");
        const char* s1 = std::find(cb, ce, '/');
        int64_t index = CheckIndex(cb, s1, v, "face index", "vertices", path, line.number, t.items[i]);
        if (i <= 3) first[i - 1] = index;
        if (s1 == ce) continue;
        const char* s2 = std::find(s1 + 1, ce, '/');
        if (s2 == ce || s2 > s1 + 1)
          CheckIndex(s1 + 1, s2, vt, "texture coordinate index", "texture coordinates", path, line.number, t.items[i]);
        if (s2 == ce) continue;
        CheckIndex(s2 + 1, ce, vn, "normal index", "normals", path, line.number, t.items[i]);
      }
      if (corners == 3 && (first[0] == first[1] || first[1] == first[2] || first[2] == first[0])) {
        ++scan.degenerate;
        std::memset(&scan.text[line.begin], ' ', line.end - line.begin);
      }
    } else if (key == "usemtl") {
      if (t.size() < 2) throw Error(loc(), "usemtl needs a material name");
      if (used.insert(t[1]).second) scan.usemtl.push_back({t[1], line.number});
    } else if (key == "mtllib") {
      for (size_t i = 1; i < t.size(); ++i) scan.mtllib_line.emplace(t[i], line.number);
    } else if (key != "g" && key != "o" && key != "s") {
      if (scan.ignored++ == 0) {
        scan.first_ignored = key;
        scan.first_ignored_line = line.number;
      }
      std::memset(&scan.text[line.begin], ' ', line.end - line.begin);
    }
  }
  return scan;
}

// What the scan of one MTL file found, per material.
struct MtlInfo {
  std::map<std::string, int> line;        // key -> line of its (last) statement
  std::map<std::string, size_t> numbers;  // key -> how many numbers it gave
  struct Parameter {
    std::string key;  // without the sheer_ prefix
    std::vector<std::string> values;
    int line;
  };
  std::vector<Parameter> sheer;  // sheer_ keys in file order
  int newmtl_line = 0;
};

struct MtlFile {
  std::string path;
  std::map<std::string, MtlInfo> materials;
  size_t first = 0, end = 0;  // the tinyobjloader materials it gave
};

MtlFile ScanMtl(const std::string& text, const std::string& path) {
  CheckText(text, path, "MTL");
  static const std::set<std::string> numeric = {"Ka", "Kd", "Ks", "Ke", "Tf", "Ns", "Ni", "d", "Tr", "illum"};
  MtlFile file;
  file.path = path;
  MtlInfo* current = &file.materials[""];
  Tokens t;
  Line line;
  while (NextLine(text, &line)) {
    Tokenize(text.data() + line.begin, text.data() + line.end, &t);
    if (t.size() == 0) continue;
    FileLoc loc{path, line.number};
    std::string key = t[0];
    if (key == "newmtl") {
      // tinyobjloader names the material by the rest of the line
      std::string name(text.data() + line.begin, text.data() + line.end);
      size_t at = name.find("newmtl") + 6;
      name = at < name.size() ? name.substr(at + 1) : std::string();
      size_t last = name.find_last_not_of(" \t");
      name = last == std::string::npos ? "" : name.substr(0, last + 1);
      if (name.empty()) throw Error(loc, "newmtl needs a material name");
      current = &file.materials[name];
      *current = MtlInfo{};
      current->newmtl_line = line.number;
      continue;
    }
    current->line[key] = line.number;
    if (numeric.count(key)) {
      if (t.size() < 2) throw Error(loc, key + " needs a value");
      if (key == "Ka" || key == "Tf") continue;  // may name spectral or XYZ data
      std::vector<float> values = ReadNumbers(t, 1, loc, key);
      size_t expected = (key == "Kd" || key == "Ks" || key == "Ke") ? 3 : 1;
      if (values.size() != expected && !(expected == 3 && values.size() == 1))
        throw Error(loc, key + " takes " + (expected == 3 ? std::string("1 or 3 numbers") : std::string("1 number")) +
                             ", got " + std::to_string(values.size()));
      current->numbers[key] = values.size();
    } else if (key.rfind("sheer_", 0) == 0) {
      MtlInfo::Parameter p{key.substr(6), {}, line.number};
      for (size_t i = 1; i < t.size(); ++i) p.values.push_back(t[i]);
      if (p.values.empty()) throw Error(loc, key + " needs a value");
      current->sheer.push_back(p);
    }
  }
  return file;
}

// Finds a file in its folder, ignoring case where the exact name is missing.
std::string FindFile(const fs::path& dir, const std::string& name) {
  fs::path exact = dir / name;
  std::error_code ec;
  if (fs::exists(exact, ec)) return exact.string();
  fs::path wanted = exact.filename();
  auto lower = [](std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
  };
  for (auto it = fs::directory_iterator(exact.parent_path(), ec); !ec && it != fs::directory_iterator();
       it.increment(ec))
    if (lower(it->path().filename().string()) == lower(wanted.string())) return it->path().string();
  return "";
}

// Reads the MTL files an OBJ names, scanning each before tinyobjloader parses it.
class MtlReader : public tinyobj::MaterialReader {
 public:
  MtlReader(const std::string& obj_path, const ObjScan& scan) : obj_path_(obj_path), scan_(scan) {}

  bool operator()(const std::string& name, std::vector<tinyobj::material_t>* materials,
                  std::map<std::string, int>* names, std::string* warn, std::string* err) override {
    std::string path = FindFile(fs::path(obj_path_).parent_path(), name);
    auto line = scan_.mtllib_line.find(name);
    FileLoc loc{obj_path_, line == scan_.mtllib_line.end() ? 0 : line->second};
    if (path.empty()) {
      Warning(loc, "material library '" + name + "' not found; its materials are the default material");
      return false;
    }
    std::string text = ReadText(path, "material library");
    MtlFile file = ScanMtl(text, path);
    file.first = materials->size();
    std::istringstream in(text);
    tinyobj::LoadMtl(names, materials, &in, warn, err);
    file.end = materials->size();
    files.push_back(std::move(file));
    return true;
  }

  std::vector<MtlFile> files;

 private:
  std::string obj_path_;
  const ObjScan& scan_;
};

Vec3 ToVec3(const tinyobj::real_t* c, size_t numbers) { return numbers == 1 ? Vec3(c[0]) : Vec3(c[0], c[1], c[2]); }

// The MTL statement that sets a material parameter, for error messages.
const char* MtlKeyOf(const std::string& parameter, MaterialType type) {
  if (parameter == "color") return type == MaterialType::kMirror ? "Ks" : (type == MaterialType::kGlass ? "Tf" : "Kd");
  if (parameter == "specular") return "Ks";
  if (parameter == "emission") return "Ke";
  if (parameter == "roughness") return "Ns";
  if (parameter == "ior") return "Ni";
  return nullptr;
}

// Maps one MTL material into a Sheer material (docs/scene-format.md, "MTL keys").
Material ConvertMaterial(const tinyobj::material_t& mtl, const MtlFile& file) {
  auto info_it = file.materials.find(mtl.name);
  const MtlInfo info = info_it == file.materials.end() ? MtlInfo{} : info_it->second;
  auto has = [&](const char* key) { return info.line.count(key) > 0; };
  auto numbers = [&](const char* key) {
    auto it = info.numbers.find(key);
    return it == info.numbers.end() ? size_t(3) : it->second;
  };
  auto loc = [&](const std::string& key) {
    auto it = info.line.find(key);
    return FileLoc{file.path, it == info.line.end() ? info.newmtl_line : it->second};
  };
  const std::string label = "material '" + mtl.name + "': ";

  Material m;
  Vec3 kd = ToVec3(mtl.diffuse, numbers("Kd"));
  Vec3 ks = ToVec3(mtl.specular, numbers("Ks"));
  m.color = kd;
  m.emission = ToVec3(mtl.emission, numbers("Ke"));
  if (!(mtl.dissolve >= 0 && mtl.dissolve <= 1)) {
    const char* key = has("d") ? "d" : "Tr";
    throw Error(loc(key),
                label + key + " must be in [0, 1], got " + Format(has("d") ? mtl.dissolve : 1 - mtl.dissolve));
  }
  if (has("Ns") && !(mtl.shininess >= 0))
    throw Error(loc("Ns"), label + "Ns must be >= 0, got " + Format(mtl.shininess));
  bool has_ks = MaxComponent(ks) > 0;
  bool has_tf = MaxComponent(Vec3(mtl.transmittance[0], mtl.transmittance[1], mtl.transmittance[2])) > 0;
  if (mtl.illum == 3 || mtl.illum == 5) {
    m.type = MaterialType::kMirror;
    m.color = has_ks ? ks : kd;
  } else if (mtl.illum == 4 || mtl.illum == 6 || mtl.illum == 7 || mtl.dissolve < 1) {
    m.type = MaterialType::kGlass;
    m.color = has_tf ? Vec3(mtl.transmittance[0], mtl.transmittance[1], mtl.transmittance[2]) : Vec3(1.0f);
  } else if (has_ks && mtl.illum == 2) {
    m.type = MaterialType::kGlossy;
    m.specular = ks;
  }

  // sheer_ keys, in file order
  auto set_by_sheer = [&](const char* key) {
    for (const MtlInfo::Parameter& p : info.sheer)
      if (p.key == key) return true;
    return false;
  };
  for (const MtlInfo::Parameter& p : info.sheer) {
    FileLoc where{file.path, p.line};
    if (p.key == "type") {
      if (p.values.size() != 1 || !ParseMaterialType(p.values[0], &m.type))
        throw Error(where, label + "unknown material type '" + Shown(p.values[0]) +
                               "' (lambert, glossy, mirror, glass or woven)");
      if (m.type == MaterialType::kWoven) {
        Material voile = DefaultVoile();
        if (!set_by_sheer("roughness")) m.roughness = voile.roughness;
        if (!set_by_sheer("ior")) m.ior = voile.ior;
      }
      continue;
    }
    std::vector<float> values;
    for (const std::string& s : p.values) {
      float v = 0;
      bool finite = true;
      if (!ParseNumber(s.data(), s.data() + s.size(), &v, &finite) || !finite)
        throw Error(where, label + "bad number '" + Shown(s) + "' in sheer_" + p.key);
      values.push_back(v);
    }
    std::string problem = SetMaterialParameter(&m, p.key, values);
    if (!problem.empty()) throw Error(where, label + problem);
  }

  // Ns and Ni where the type uses them, unless a sheer_ key set them
  bool rough = m.type == MaterialType::kGlossy || m.type == MaterialType::kWoven;
  if (rough && has("Ns") && !set_by_sheer("roughness"))
    m.roughness = Clamp(std::pow(2.0f / (float(mtl.shininess) + 2.0f), 0.25f), 0.02f, 1.0f);
  bool refractive = m.type == MaterialType::kGlass || m.type == MaterialType::kWoven;
  if (refractive && has("Ni") && !set_by_sheer("ior")) {
    if (!(mtl.ior >= 1 && mtl.ior <= 3)) throw Error(loc("Ni"), label + "Ni must be in [1, 3], got " + Format(mtl.ior));
    m.ior = mtl.ior;
  }

  std::string problem = ValidateMaterial(m);
  if (!problem.empty()) {
    std::string parameter = problem.substr(0, problem.find(' '));
    const char* key = MtlKeyOf(parameter, m.type);
    std::string statement = key && has(key) ? key : "sheer_" + parameter;
    throw Error(loc(statement), label + problem + (key && has(key) ? std::string(" (from ") + key + ")" : ""));
  }
  return m;
}

// Emitting triangles of one shape and material, gathered into one point light.
struct Emitter {
  Vec3 weighted_center = Vec3(0.0f);
  Vec3 normal = Vec3(0.0f);  // sum of area-weighted normals
  float area = 0;
  Vec3 emission;
};

}  // namespace

void LoadObj(const std::string& obj_path, Scene* scene) {
  std::string text = ReadText(obj_path, "OBJ file");
  ObjScan scan = ScanObj(text, obj_path);
  if (scan.ignored > 0)
    Warning(FileLoc{obj_path, scan.first_ignored_line}, "ignored " + std::to_string(scan.ignored) +
                                                            " statement(s) Sheer does not use (first: '" +
                                                            scan.first_ignored + "')");

  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> mtls;
  std::string warn, err;
  MtlReader reader(obj_path, scan);
  std::istringstream in(std::move(scan.text));
  if (!tinyobj::LoadObj(&attrib, &shapes, &mtls, &warn, &err, &in, &reader, false, false))
    throw Error(FileLoc{obj_path}, "tinyobjloader: " + err.substr(0, err.find('\n')));

  // Materials: MTL materials by name, shared with the scene's
  std::vector<uint32_t> material_of(mtls.size());
  for (const MtlFile& file : reader.files) {
    for (size_t i = file.first; i < file.end; ++i) {
      if (mtls[i].name.empty()) continue;
      Material m = ConvertMaterial(mtls[i], file);
      material_of[i] = scene->MaterialIndex(mtls[i].name);
      scene->materials[material_of[i]] = m;
    }
  }
  std::set<std::string> defined;
  for (const auto& m : mtls) defined.insert(m.name);
  for (const auto& [name, line] : scan.usemtl)
    if (!defined.count(name))
      Warning(FileLoc{obj_path, line}, "material '" + name + "' is not defined; using the default material");

  // Faces: drop repeated corners, triangulate, keep vn normals where given
  Triangles& out = scene->triangles;
  size_t first_triangle = out.size();
  size_t degenerate = scan.degenerate;
  uint32_t default_material = kNoMaterial;
  std::map<std::pair<size_t, uint32_t>, Emitter> emitters;
  std::vector<tinyobj::index_t> corners;
  std::vector<Vec3> p;
  std::vector<uint32_t> tris;
  auto position = [&](int i) {
    const float* v = &attrib.vertices[3 * size_t(i)];
    return Vec3(v[0], v[1], v[2]);
  };
  for (size_t s = 0; s < shapes.size(); ++s) {
    const tinyobj::mesh_t& mesh = shapes[s].mesh;
    size_t offset = 0;
    for (size_t f = 0; f < mesh.num_face_vertices.size(); ++f) {
      size_t n = mesh.num_face_vertices[f];
      corners.clear();
      p.clear();
      for (size_t k = 0; k < n; ++k) {
        tinyobj::index_t c = mesh.indices[offset + k];
        if (!p.empty() && (c.vertex_index == corners.back().vertex_index || position(c.vertex_index) == p.back()))
          continue;
        corners.push_back(c);
        p.push_back(position(c.vertex_index));
      }
      offset += n;
      while (p.size() > 1 && (corners.front().vertex_index == corners.back().vertex_index || p.front() == p.back())) {
        corners.pop_back();
        p.pop_back();
      }
      tris.clear();
      if (p.size() < 3 || TriangulatePolygon(p.data(), int(p.size()), &tris) == 0) {
        ++degenerate;
        continue;
      }
      int mtl = mesh.material_ids.empty() ? -1 : mesh.material_ids[f];
      uint32_t material;
      if (mtl >= 0 && size_t(mtl) < mtls.size() && !mtls[mtl].name.empty()) {
        material = material_of[mtl];
      } else {
        if (default_material == kNoMaterial) default_material = scene->MaterialIndex("default");
        material = default_material;
      }
      for (size_t k = 0; k < tris.size(); k += 3) {
        Vec3 a = p[tris[k]], b = p[tris[k + 1]], c = p[tris[k + 2]];
        Vec3 cross = Cross(b - a, c - a);
        Vec3 ng = Normalize(cross);
        Vec3 shading[3];
        for (int j = 0; j < 3; ++j) {
          int vn = corners[tris[k + j]].normal_index;
          Vec3 nv = vn >= 0 ? Vec3(attrib.normals[3 * vn], attrib.normals[3 * vn + 1], attrib.normals[3 * vn + 2])
                            : Vec3(0.0f);
          shading[j] = LengthSquared(nv) > 0 && IsFinite(Normalize(nv)) ? Normalize(nv) : ng;
        }
        out.push_back(a, b, c, shading[0], shading[1], shading[2], material);
        if (MaxComponent(scene->materials[material].emission) > 0) {
          Emitter& e = emitters[{s, material}];
          float area = 0.5f * Length(cross);
          e.weighted_center += (a + b + c) * (area / 3);
          e.normal += cross * 0.5f;
          e.area += area;
          e.emission = scene->materials[material].emission;
        }
      }
    }
  }
  if (degenerate > 0)
    Warning(FileLoc{obj_path},
            "dropped " + std::to_string(degenerate) + " degenerate face(s) (zero area or repeated vertices)");
  if (out.size() == first_triangle)
    throw Error(FileLoc{obj_path}, degenerate > 0 ? "no triangles (every face is degenerate)" : "no triangles");

  // Emitters: a point light just in front of each group, facing into the model
  Aabb bounds;
  for (size_t i = first_triangle; i < out.size(); ++i) {
    bounds.Grow(out.p0[i]);
    bounds.Grow(out.p1[i]);
    bounds.Grow(out.p2[i]);
  }
  // Float precision: ray offsets and hit tests give the same image from 1e-5 to 1e9 units across
  float size = MaxComponent(bounds.Extent());
  if (size < 1e-5f || size > 1e9f) {
    char message[160];
    std::snprintf(message, sizeof(message),
                  "the model is %g units across; images are right for 1e-5 to 1e9 (float precision): scale it",
                  double(size));
    Warning(FileLoc{obj_path}, message);
  }
  float offset = 0.01f * Length(bounds.Extent());
  for (const auto& [key, e] : emitters) {
    if (!(e.area > 0)) continue;
    Vec3 center = e.weighted_center / e.area;
    Vec3 n = LengthSquared(e.normal) > 0 ? Normalize(e.normal) : Vec3(0.0f);
    if (Dot(n, bounds.Center() - center) < 0) n = -n;
    PointLight light;
    light.position = center + n * offset;
    light.intensity = e.emission * e.area;
    scene->lights.push_back(light);
  }
}

Scene LoadObjScene(const std::string& obj_path) {
  Scene scene;
  scene.source = obj_path;
  LoadObj(obj_path, &scene);

  // Camera on +z looking along -z at the centre; the front of the box fits the vertical fov
  Aabb bounds = scene.Bounds();
  Vec3 extent = bounds.Extent();
  float half_fov = 0.5f * scene.camera.fov_y * kPi / 180;
  float half_size = 0.5f * std::fmax(std::fmax(extent.x, extent.y), 1e-6f);
  float distance = 0.5f * extent.z + 1.1f * half_size / std::tan(half_fov);
  scene.camera.target = bounds.Center();
  scene.camera.position = bounds.Center() + Vec3(0, 0, distance);
  scene.camera.up = Vec3(0, 1, 0);

  // A head light where the model has no emitters: irradiance about 1 at the target
  if (scene.lights.empty()) {
    PointLight head;
    head.position = scene.camera.position;
    head.intensity = Vec3(distance * distance);
    scene.lights.push_back(head);
  }
  scene.ambient = Vec3(0.02f);
  return scene;
}

}  // namespace sheer
