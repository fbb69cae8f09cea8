#include "bsdf/params.h"

#include <cmath>
#include <cstring>
#include <sstream>

namespace sheer {

namespace {

const char* kTypeNames[] = {"lambert", "glossy", "mirror", "glass", "woven"};

std::string Format(float v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// "" when every value lies in [lo, hi] (open at hi where hi_open) and is finite.
std::string CheckRange(const std::string& key, const std::vector<float>& values, float lo, float hi,
                       bool hi_open = false) {
  for (float v : values) {
    bool ok = std::isfinite(v) && v >= lo && (hi_open ? v < hi : v <= hi);
    if (!ok) {
      std::string upper = std::isinf(hi) ? "inf)" : Format(hi) + (hi_open ? ")" : "]");
      return key + " must be in [" + Format(lo) + ", " + upper + ", got " + Format(v);
    }
  }
  return "";
}

// Reads 1 or 3 values as a colour.
std::string ReadColor(const std::string& key, const std::vector<float>& values, float lo, float hi, Vec3* out) {
  if (values.size() != 1 && values.size() != 3)
    return key + " takes 1 or 3 numbers, got " + std::to_string(values.size());
  std::string problem = CheckRange(key, values, lo, hi);
  if (!problem.empty()) return problem;
  *out = values.size() == 1 ? Vec3(values[0]) : Vec3(values[0], values[1], values[2]);
  return "";
}

std::string ReadScalar(const std::string& key, const std::vector<float>& values, float lo, float hi, float* out,
                       bool hi_open = false) {
  if (values.size() != 1) return key + " takes 1 number, got " + std::to_string(values.size());
  std::string problem = CheckRange(key, values, lo, hi, hi_open);
  if (problem.empty()) *out = values[0];
  return problem;
}

// Yarn density and width given separately; the cover is their product once both are known.
struct YarnPending {
  float density = 0, width = 0;
};

}  // namespace

bool ParseMaterialType(const std::string& name, MaterialType* type) {
  for (uint32_t i = 0; i < 5; ++i) {
    if (name == kTypeNames[i]) {
      *type = MaterialType(i);
      return true;
    }
  }
  return false;
}

const char* MaterialTypeName(MaterialType type) { return kTypeNames[uint32_t(type) % 5]; }

std::string SetMaterialParameter(Material* m, const std::string& key, const std::vector<float>& values) {
  WovenParams& w = m->woven;
  const float inf = INFINITY;
  if (key == "color") return ReadColor(key, values, 0, 1, &m->color);
  if (key == "specular") return ReadColor(key, values, 0, 1, &m->specular);
  if (key == "emission") return ReadColor(key, values, 0, inf, &m->emission);
  if (key == "roughness") return ReadScalar(key, values, 0.02f, 1, &m->roughness);
  if (key == "ior") return ReadScalar(key, values, 1, 3, &m->ior);
  if (key == "warp_cover") return ReadScalar(key, values, 0, 1, &w.warp_cover, true);
  if (key == "weft_cover") return ReadScalar(key, values, 0, 1, &w.weft_cover, true);
  if (key == "thickness_ratio") return ReadScalar(key, values, 0, 10, &w.thickness_ratio);
  if (key == "t_ms") return ReadScalar(key, values, 0, 1, &w.t_ms);
  if (key == "k_a") return ReadScalar(key, values, 0, 1, &w.k_a);
  if (key == "tb0") return ReadColor(key, values, 0, 1, &w.tb0);
  if (key == "sigma") {
    Vec3 sigma;
    std::string problem = ReadColor(key, values, 0, inf, &sigma);
    if (problem.empty()) w.tb0 = Exp(-sigma);
    return problem;
  }
  if (key == "k_t") {
    float kt = 0;
    std::string problem = ReadScalar(key, values, 0, 1, &kt);
    if (problem.empty()) w.warp_cover = w.weft_cover = 1 - std::sqrt(kt);
    return problem;
  }
  if (key == "yarn_density" || key == "yarn_width") {
    float v = 0;
    std::string problem = ReadScalar(key, values, 0, inf, &v);
    if (!problem.empty()) return problem;
    if (v <= 0) return key + " must be positive, got " + Format(v);
    (key == "yarn_density" ? m->yarn_density : m->yarn_width) = v;
    if (m->yarn_density > 0 && m->yarn_width > 0) {
      float d = m->yarn_density * m->yarn_width;
      if (d >= 1) return "yarn_density x yarn_width must be below 1 (no gaps left between yarns), got " + Format(d);
      w.warp_cover = w.weft_cover = d;
    }
    return "";
  }
  return "unknown material parameter '" + key + "'";
}

std::string ValidateMaterial(const Material& m) {
  const float inf = INFINITY;
  const WovenParams& w = m.woven;
  std::string problem;
  auto check = [&](const std::string& key, std::vector<float> v, float lo, float hi, bool hi_open = false) {
    if (problem.empty()) problem = CheckRange(key, v, lo, hi, hi_open);
  };
  check("color", {m.color.x, m.color.y, m.color.z}, 0, 1);
  check("specular", {m.specular.x, m.specular.y, m.specular.z}, 0, 1);
  check("emission", {m.emission.x, m.emission.y, m.emission.z}, 0, inf);
  check("roughness", {m.roughness}, 0.02f, 1);
  check("ior", {m.ior}, 1, 3);
  check("warp_cover", {w.warp_cover}, 0, 1, true);
  check("weft_cover", {w.weft_cover}, 0, 1, true);
  check("thickness_ratio", {w.thickness_ratio}, 0, 10);
  check("tb0", {w.tb0.x, w.tb0.y, w.tb0.z}, 0, 1);
  check("t_ms", {w.t_ms}, 0, 1);
  check("k_a", {w.k_a}, 0, 1);
  return problem;
}

Material DefaultVoile() {
  Material m;
  m.type = MaterialType::kWoven;
  m.color = Vec3(0.95f);
  m.roughness = 0.35f;
  m.ior = 1.46f;
  return m;
}

}  // namespace sheer
