// sheer bsdf: evaluate, measure and plot the materials' BSDFs.
//   sheer bsdf eval --wo 30,0 --wi 150,0 [--param key=value ...] [--json]
//   sheer bsdf furnace [--param key=value ...] [--samples N] [--json]
//   sheer bsdf plot --out DIR [--param key=value ...]
//   sheer bsdf table --out src/bsdf/single_scattering_table.h
// Angles are degrees: THETA from +z (the normal; above 90 is the far side), PHI from +x (the warp).
#include <stb_truetype.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "app/commands.h"
#include "base/error.h"
#include "base/image.h"
#include "bsdf/albedo.h"
#include "bsdf/bsdf.h"
#include "bsdf/params.h"

namespace sheer {

namespace {

constexpr float kDegrees = kPi / 180.0f;

Vec3 Direction(float theta_deg, float phi_deg) {
  float t = theta_deg * kDegrees, p = phi_deg * kDegrees;
  return Vec3(sinf(t) * cosf(p), sinf(t) * sinf(p), cosf(t));
}

// "THETA,PHI" in degrees.
Vec3 ParseDirection(const std::string& option, const std::string& text) {
  float theta = 0, phi = 0;
  char extra = 0;
  if (std::sscanf(text.c_str(), "%f,%f%c", &theta, &phi, &extra) != 2 || !std::isfinite(theta) || !std::isfinite(phi))
    throw Error(option + " takes THETA,PHI in degrees (e.g. 30,0), got '" + text + "'");
  return Direction(theta, phi);
}

// The material from DefaultVoile() and --param key=value settings (value: numbers separated by commas).
Material ParseMaterial(const std::vector<std::string>& params) {
  Material m = DefaultVoile();
  for (const std::string& p : params) {
    size_t eq = p.find('=');
    if (eq == std::string::npos || eq == 0) throw Error("--param takes key=value, got '" + p + "'");
    std::string key = p.substr(0, eq), value = p.substr(eq + 1);
    if (key == "type") {
      if (!ParseMaterialType(value, &m.type))
        throw Error("--param type: unknown material type '" + value +
                    "' (expected lambert, glossy, mirror, glass or woven)");
      continue;
    }
    std::vector<float> values;
    std::stringstream in(value);
    std::string item;
    while (std::getline(in, item, ',')) {
      char* end = nullptr;
      float v = std::strtof(item.c_str(), &end);
      if (item.empty() || *end != 0) throw Error("--param " + key + ": '" + value + "' is not a list of numbers");
      values.push_back(v);
    }
    std::string problem = SetMaterialParameter(&m, key, values);
    if (!problem.empty()) throw Error("--param " + p + ": " + problem);
  }
  std::string problem = ValidateMaterial(m);
  if (!problem.empty()) throw Error("material: " + problem);
  return m;
}

nlohmann::json Json(Vec3 v) { return nlohmann::json::array({v.x, v.y, v.z}); }

std::string Text(Vec3 v) {
  char s[96];
  if (v.x == v.y && v.y == v.z)
    std::snprintf(s, sizeof(s), "%.6g", double(v.x));
  else
    std::snprintf(s, sizeof(s), "(%.6g, %.6g, %.6g)", double(v.x), double(v.y), double(v.z));
  return s;
}

// ---- eval ----

int RunEval(const Material& m, Vec3 wo, Vec3 wi, bool json) {
  nlohmann::json out;
  out["material"] = MaterialTypeName(m.type);
  out["wo"] = Json(wo);
  out["wi"] = Json(wi);
  Vec3 f = EvalBsdf(m, wo, wi);
  std::vector<std::pair<std::string, Vec3>> rows;
  if (m.type == MaterialType::kWoven) {
    bool back = wo.z < 0;
    WovenTerms t = EvalWovenTerms(m, back ? -wo : wo, back ? -wi : wi);
    rows = {{"openness O(wo)", Vec3(t.openness)},
            {"through_yarn Tb(wo)", t.through_yarn},
            {"delta Td(wo)", t.delta},
            {"share S", t.share},
            {"reflection fR", Vec3(t.reflection)},
            {"transmission fT", Vec3(t.transmission)},
            {"body fms", Vec3(t.body)}};
  }
  SpecularLobes lobes = Specular(m, wo);
  rows.push_back({"specular reflect_weight", lobes.reflect_weight});
  rows.push_back({"specular transmit_weight", lobes.transmit_weight});
  rows.push_back({"f", f});
  rows.push_back({"f |wi.z|", f * fabsf(wi.z)});
  rows.push_back({"pdf", Vec3(PdfBsdf(m, wo, wi))});
  if (json) {
    for (auto& [name, v] : rows) out[name.substr(0, name.find(' '))] = Json(v);
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  std::printf("material %s, wo (%.4f, %.4f, %.4f), wi (%.4f, %.4f, %.4f)\n", MaterialTypeName(m.type), double(wo.x),
              double(wo.y), double(wo.z), double(wi.x), double(wi.y), double(wi.z));
  for (auto& [name, v] : rows) std::printf("  %-26s %s\n", name.c_str(), Text(v).c_str());
  return 0;
}

// ---- furnace ----

std::vector<Vec3> FurnaceDirections() {
  std::vector<Vec3> wo;
  for (int d = 0; d < 90; ++d) wo.push_back(Direction(float(d), 0));
  return wo;
}

int RunFurnace(const Material& m, BackendKind backend, int64_t samples, bool json) {
  std::vector<Albedo> albedo = MeasureAlbedo(backend, m, FurnaceDirections(), samples);
  if (json) {
    nlohmann::json rows = nlohmann::json::array();
    for (size_t d = 0; d < albedo.size(); ++d)
      rows.push_back({{"theta", d},
                      {"reflected", Json(albedo[d].reflected)},
                      {"transmitted", Json(albedo[d].transmitted)},
                      {"delta", Json(albedo[d].delta)},
                      {"total", Json(albedo[d].Total())}});
    nlohmann::json out = {{"material", MaterialTypeName(m.type)}, {"samples", samples}, {"albedo", rows}};
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  std::printf("white furnace of %s, %lld samples per angle (channel means)\n", MaterialTypeName(m.type),
              (long long)samples);
  std::printf("theta  reflected  transmitted  delta    total\n");
  for (size_t d = 0; d < albedo.size(); ++d) {
    const Albedo& a = albedo[d];
    std::printf("%5zu  %9.4f  %11.4f  %6.4f  %7.4f\n", d, double(Average(a.reflected)), double(Average(a.transmitted)),
                double(Average(a.delta)), double(Average(a.Total())));
  }
  return 0;
}

// ---- plot: a small canvas with lines, discs and text ----

struct Canvas {
  Image image;
  stbtt_fontinfo font;
  std::vector<unsigned char> font_data;

  Canvas(int w, int h) : image(w, h) {
    std::fill(image.pixels.begin(), image.pixels.end(), Vec3(1));
    const char* path = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(std::string("plot: cannot read the font ") + path + " (install fonts-dejavu-core)");
    font_data.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (!stbtt_InitFont(&font, font_data.data(), 0)) throw Error(std::string("plot: bad font file ") + path);
  }

  void Blend(int x, int y, Vec3 c, float a) {
    if (x < 0 || y < 0 || x >= image.width || y >= image.height || a <= 0) return;
    Vec3& p = image.At(x, y);
    p = Lerp(std::min(a, 1.0f), p, c);
  }

  // A disc of radius r with a one-pixel soft edge.
  void Dot(float cx, float cy, float r, Vec3 c) {
    for (int y = int(cy - r - 1); y <= int(cy + r + 1); ++y)
      for (int x = int(cx - r - 1); x <= int(cx + r + 1); ++x) {
        float d = std::hypot(float(x) + 0.5f - cx, float(y) + 0.5f - cy);
        Blend(x, y, c, Clamp(r + 0.5f - d, 0.0f, 1.0f));
      }
  }

  void Line(float x0, float y0, float x1, float y1, Vec3 c, float width = 1.5f, float dash = 0) {
    float len = std::hypot(x1 - x0, y1 - y0);
    int steps = std::max(1, int(len * 2));
    for (int s = 0; s <= steps; ++s) {
      float t = float(s) / float(steps);
      if (dash > 0 && int(t * len / dash) % 2 == 1) continue;
      Dot(x0 + (x1 - x0) * t, y0 + (y1 - y0) * t, width * 0.5f, c);
    }
  }

  void Arrow(float x0, float y0, float x1, float y1, Vec3 c, float width = 2) {
    Line(x0, y0, x1, y1, c, width);
    float a = std::atan2(y1 - y0, x1 - x0);
    for (float side : {-1.0f, 1.0f})
      Line(x1, y1, x1 - 12 * std::cos(a + side * 0.45f), y1 - 12 * std::sin(a + side * 0.45f), c, width);
  }

  float TextWidth(const std::string& s, float size) {
    float scale = stbtt_ScaleForPixelHeight(&font, size);
    float w = 0;
    for (char ch : s) {
      int advance, lsb;
      stbtt_GetCodepointHMetrics(&font, (unsigned char)ch, &advance, &lsb);
      w += float(advance) * scale;
    }
    return w;
  }

  // Text with its baseline at y; align 0 left, 0.5 centred, 1 right.
  void Write(float x, float y, const std::string& s, float size = 16, Vec3 c = Vec3(0), float align = 0) {
    float scale = stbtt_ScaleForPixelHeight(&font, size);
    x -= align * TextWidth(s, size);
    for (char ch : s) {
      int advance, lsb, x0, y0, x1, y1;
      stbtt_GetCodepointHMetrics(&font, (unsigned char)ch, &advance, &lsb);
      stbtt_GetCodepointBitmapBox(&font, (unsigned char)ch, scale, scale, &x0, &y0, &x1, &y1);
      int w = x1 - x0, h = y1 - y0;
      if (w > 0 && h > 0) {
        std::vector<unsigned char> glyph(size_t(w * h));
        stbtt_MakeCodepointBitmap(&font, glyph.data(), w, h, w, scale, scale, (unsigned char)ch);
        for (int gy = 0; gy < h; ++gy)
          for (int gx = 0; gx < w; ++gx)
            Blend(int(x) + x0 + gx, int(y) + y0 + gy, c, float(glyph[size_t(gy * w + gx)]) / 255.0f);
      }
      x += float(advance) * scale;
    }
  }
};

const Vec3 kGrid(0.82f), kAxis(0.35f), kReflectColor(0.05f, 0.25f, 0.85f), kTransmitColor(0.9f, 0.35f, 0.0f),
    kBodyColor(0.1f, 0.6f, 0.15f), kTotalColor(0.55f), kDeltaColor(0.6f, 0.0f, 0.6f);

std::string Format(const char* format, double v) {
  char s[64];
  std::snprintf(s, sizeof(s), format, v);
  return s;
}

std::string MaterialLine(const Material& m) {
  char s[256];
  if (m.type != MaterialType::kWoven) {
    std::snprintf(s, sizeof(s), "%s, colour %.2f, roughness %.2f, ior %.2f", MaterialTypeName(m.type),
                  double(Average(m.color)), double(m.roughness), double(m.ior));
    return s;
  }
  const WovenParams& w = m.woven;
  std::snprintf(s, sizeof(s), "woven: r %.2f, ior %.2f, d_w %.2f, d_f %.2f, s %.2f, Tb0 %.2f, t_ms %.2f, colour %.2f",
                double(m.roughness), double(m.ior), double(w.warp_cover), double(w.weft_cover),
                double(w.thickness_ratio), double(Average(w.tb0)), double(w.t_ms), double(Average(m.color)));
  return s;
}

// The lobes of f(wo, wi) |wi.z| with wi swept around the plane of incidence (phi = 0 and 180).
struct PlaneLobes {
  float reflection = 0, transmission = 0, body = 0, total = 0;
};

PlaneLobes LobesAt(const Material& m, Vec3 wo, Vec3 wi) {
  PlaneLobes l;
  float c = fabsf(wi.z);
  l.total = Average(EvalBsdf(m, wo, wi)) * c;
  if (m.type == MaterialType::kWoven) {
    WovenTerms t = EvalWovenTerms(m, wo, wi);
    l.reflection = Average(t.share) * t.reflection * c;
    l.transmission = Average(t.share * m.color) * t.transmission * c;
    l.body = Average(t.share * m.color) * t.body * c;
  }
  return l;
}

void PolarPanel(Canvas& cv, const Material& m, float theta_o, float x0, float y0, float size) {
  float cx = x0 + size * 0.5f, cy = y0 + size * 0.5f + 10, radius = size * 0.36f;
  Vec3 wo = Direction(theta_o, 0);
  const int n = 720;
  std::vector<PlaneLobes> lobes(n + 1);
  float peak = 0;
  for (int i = 0; i <= n; ++i) {
    float a = -180.0f + 360.0f * float(i) / float(n);
    lobes[size_t(i)] = LobesAt(m, wo, Direction(a, 0));
    peak = std::max(peak, lobes[size_t(i)].total);
  }
  if (peak <= 0) peak = 1;
  // Grid: circles at quarter steps of the (square-root) radius, spokes every 30 degrees.
  for (int k = 1; k <= 4; ++k) {
    float r = radius * float(k) / 4;
    for (int s = 0; s < 360; ++s) {
      float a0 = float(s) * kDegrees, a1 = float(s + 1) * kDegrees;
      cv.Line(cx + r * std::sin(a0), cy - r * std::cos(a0), cx + r * std::sin(a1), cy - r * std::cos(a1), kGrid, 1);
    }
    float a = 135 * kDegrees;
    cv.Write(cx + r * std::sin(a) + 3, cy - r * std::cos(a) + 12, Format("%.3g", double(peak) * k * k / 16), 11,
             Vec3(0.5f));
  }
  for (int a = 0; a < 360; a += 30) {
    float s = std::sin(float(a) * kDegrees), c = std::cos(float(a) * kDegrees);
    cv.Line(cx, cy, cx + radius * s, cy - radius * c, kGrid, 1);
    int label = a <= 180 ? a : a - 360;
    cv.Write(cx + (radius + 16) * s, cy - (radius + 16) * c + 5, std::to_string(label) + "\xb0", 12, kAxis, 0.5f);
  }
  cv.Line(cx - radius - 30, cy, cx + radius + 30, cy, kAxis, 2);
  cv.Write(cx + radius + 30, cy - 6, "cloth", 13, kAxis, 1);
  // The lobes.
  auto curve = [&](auto value, Vec3 color, float width) {
    for (int i = 0; i < n; ++i) {
      float a0 = (-180.0f + 360.0f * float(i) / float(n)) * kDegrees;
      float a1 = (-180.0f + 360.0f * float(i + 1) / float(n)) * kDegrees;
      float r0 = radius * std::sqrt(value(lobes[size_t(i)]) / peak);
      float r1 = radius * std::sqrt(value(lobes[size_t(i + 1)]) / peak);
      cv.Line(cx + r0 * std::sin(a0), cy - r0 * std::cos(a0), cx + r1 * std::sin(a1), cy - r1 * std::cos(a1), color,
              width);
    }
  };
  curve([](const PlaneLobes& l) { return l.total; }, kTotalColor, 4);
  if (m.type == MaterialType::kWoven) {
    curve([](const PlaneLobes& l) { return l.reflection; }, kReflectColor, 2);
    curve([](const PlaneLobes& l) { return l.transmission; }, kTransmitColor, 2);
    curve([](const PlaneLobes& l) { return l.body; }, kBodyColor, 2);
  }
  // wo and the straight-through delta lobe (its length is Td as a fraction of the outer circle).
  float so = std::sin(theta_o * kDegrees), co = std::cos(theta_o * kDegrees);
  cv.Arrow(cx, cy, cx + (radius + 40) * so, cy - (radius + 40) * co, kAxis, 1.5f);
  cv.Write(cx + (radius + 40) * so + 10, cy - (radius + 40) * co + 14, "wo", 14, kAxis);
  SpecularLobes spec = Specular(m, wo);
  float td = Average(spec.transmit_weight);
  if (td > 0) {
    float len = radius * td;
    cv.Arrow(cx, cy, cx - len * so, cy + len * co, kDeltaColor, 2.5f);
    cv.Write(cx - len * so + 8, cy + len * co + 16, Format("Td = %.3f", td), 13, kDeltaColor);
  }
  cv.Write(x0 + size * 0.5f, y0 + 24, Format("wo at %.0f\xb0", theta_o), 18, Vec3(0), 0.5f);
  cv.Write(x0 + size * 0.5f, y0 + 44, Format("radius: sqrt of f |cos wi|, outer circle %.3g /sr", peak), 13, kAxis,
           0.5f);
}

void Legend(Canvas& cv, float x, float y, bool woven) {
  struct Item {
    const char* name;
    Vec3 color;
  };
  std::vector<Item> items = {{"total f |cos wi|", kTotalColor}};
  if (woven) {
    items.push_back({"S fR  glossy reflection", kReflectColor});
    items.push_back({"S c fT  refracted transmission", kTransmitColor});
    items.push_back({"S c fms  body scattering", kBodyColor});
    items.push_back({"Td  straight through (delta, length = Td)", kDeltaColor});
  }
  float x_start = x;
  for (size_t k = 0; k < items.size(); ++k) {
    if (k == 3) {
      x = x_start;
      y += 24;
    }
    cv.Line(x, y - 5, x + 30, y - 5, items[k].color, 3);
    cv.Write(x + 38, y, items[k].name, 14);
    x += 44 + cv.TextWidth(items[k].name, 14) + 20;
  }
}

void PlotPolar(const Material& m, const std::string& path) {
  const float panel = 480;
  Canvas cv(int(2 * panel), int(2 * panel + 110));
  cv.Write(panel, 30, "BSDF lobes in the plane of incidence (phi = 0 / 180), wi swept", 20, Vec3(0), 0.5f);
  cv.Write(panel, 54, MaterialLine(m), 14, kAxis, 0.5f);
  const float angles[] = {0, 30, 60, 80};
  for (int k = 0; k < 4; ++k) PolarPanel(cv, m, angles[k], float(k % 2) * panel, 60 + float(k / 2) * panel, panel);
  Legend(cv, 20, 2 * panel + 76, m.type == MaterialType::kWoven);
  WritePng(path, cv.image);
}

// A perceptual-ish ramp from dark blue through red to yellow.
Vec3 Ramp(float t) {
  const Vec3 stops[] = {Vec3(0.0f, 0.0f, 0.02f), Vec3(0.12f, 0.02f, 0.35f), Vec3(0.6f, 0.05f, 0.2f),
                        Vec3(0.95f, 0.35f, 0.02f), Vec3(1.0f, 0.95f, 0.45f)};
  t = Clamp(t, 0.0f, 1.0f) * 4;
  int i = std::min(int(t), 3);
  return Lerp(t - float(i), stops[i], stops[i + 1]);
}

// Equal-area (Lambert azimuthal) disc of f(wo, wi) |wi.z| over one hemisphere of wi, colour by the
// square root of the value.
void HemisphereDisc(Canvas& cv, const Material& m, Vec3 wo, bool lower, float cx, float cy, float radius, float peak) {
  Image* image = &cv.image;
  int y0 = int(cy - radius);
  ParallelFor<CpuBackend>("HemisphereDisc", int64_t(2 * radius) + 1, [=](int64_t row) {
    int y = y0 + int(row);
    for (int x = int(cx - radius); x <= int(cx + radius); ++x) {
      float u = (float(x) + 0.5f - cx) / radius, v = -(float(y) + 0.5f - cy) / radius;
      float r = std::sqrt(u * u + v * v);
      if (r > 1) continue;
      float theta = 2 * std::asin(r / std::sqrt(2.0f)), phi = std::atan2(v, u);
      Vec3 wi(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta) * (lower ? -1 : 1));
      float value = Average(EvalBsdf(m, wo, wi)) * std::fabs(wi.z);
      image->At(x, y) = Ramp(std::sqrt(value / peak));
    }
  });
  for (int s = 0; s < 360; ++s) {
    float a0 = float(s) * kDegrees, a1 = float(s + 1) * kDegrees;
    cv.Line(cx + radius * std::cos(a0), cy - radius * std::sin(a0), cx + radius * std::cos(a1),
            cy - radius * std::sin(a1), kAxis, 1.5f);
  }
  cv.Line(cx - radius - 8, cy, cx + radius + 8, cy, Vec3(0.6f), 1, 4);
  cv.Line(cx, cy - radius - 8, cx, cy + radius + 8, Vec3(0.6f), 1, 4);
  cv.Write(cx + radius + 10, cy + 5, "+x", 13, kAxis);
  cv.Write(cx, cy - radius - 12, "+y", 13, kAxis, 0.5f);
}

void PlotHemisphere(const Material& m, const std::string& path) {
  const float disc = 90, cell = 2 * disc + 90;
  const float angles[] = {0, 45, 75};
  Canvas cv(int(2 * cell + 200), int(3 * cell + 110));
  cv.Write(cell + 100, 30, "f(wo, wi) |cos wi| over all wi (equal-area projection, square-root colour)", 20, Vec3(0),
           0.5f);
  cv.Write(cell + 100, 54, MaterialLine(m), 14, kAxis, 0.5f);
  cv.Write(120 + cell * 0.5f, 92, "reflection: wi above the cloth", 16, Vec3(0), 0.5f);
  cv.Write(120 + cell * 1.5f, 92, "transmission: wi below the cloth", 16, Vec3(0), 0.5f);
  for (int row = 0; row < 3; ++row) {
    Vec3 wo = Direction(angles[row], 0);
    float peak = 0;
    for (int i = 0; i < 200; ++i)
      for (int j = 0; j < 200; ++j) {
        float u = (float(i) + 0.5f) / 200 * 2 - 1, v = (float(j) + 0.5f) / 200 * 2 - 1;
        float r = std::sqrt(u * u + v * v);
        if (r > 1) continue;
        float theta = 2 * std::asin(r / std::sqrt(2.0f)), phi = std::atan2(v, u);
        for (float side : {1.0f, -1.0f}) {
          Vec3 wi(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), side * std::cos(theta));
          peak = std::max(peak, Average(EvalBsdf(m, wo, wi)) * std::fabs(wi.z));
        }
      }
    if (peak <= 0) peak = 1;
    float cy = 110 + cell * (float(row) + 0.5f);
    cv.Write(20, cy - 10, Format("wo at %.0f\xb0", angles[row]), 17);
    cv.Write(20, cy + 12, "(phi = 0)", 13, kAxis);
    HemisphereDisc(cv, m, wo, false, 120 + cell * 0.5f, cy, disc, peak);
    HemisphereDisc(cv, m, wo, true, 120 + cell * 1.5f, cy, disc, peak);
    // Colour bar.
    float bx = 120 + 2 * cell + 10, top = cy - disc, bottom = cy + disc;
    for (int y = int(top); y <= int(bottom); ++y)
      for (int x = int(bx); x < int(bx + 16); ++x) cv.image.At(x, y) = Ramp((bottom - float(y)) / (bottom - top));
    for (int k = 0; k <= 4; ++k) {
      float f = float(k) / 4;
      cv.Line(bx + 16, bottom - f * (bottom - top), bx + 20, bottom - f * (bottom - top), kAxis, 1);
      cv.Write(bx + 24, bottom - f * (bottom - top) + 4, Format("%.3g", double(peak * f * f)), 12);
    }
    cv.Write(bx, top - 8, "/sr", 12, kAxis);
  }
  WritePng(path, cv.image);
}

void PlotFurnace(const Material& m, const std::string& path) {
  std::vector<Albedo> albedo = MeasureAlbedo<CpuBackend>(m, FurnaceDirections(), 1 << 15);
  Canvas cv(900, 560);
  float x0 = 90, x1 = 860, y0 = 480, y1 = 80;
  auto px = [&](float deg) { return x0 + (x1 - x0) * deg / 90; };
  auto py = [&](float v) { return y0 + (y1 - y0) * v / 1.1f; };
  cv.Write(450, 30, "Directional albedo (white furnace) against the angle of wo", 20, Vec3(0), 0.5f);
  cv.Write(450, 54, MaterialLine(m), 14, kAxis, 0.5f);
  for (int k = 0; k <= 11; ++k) {
    float v = float(k) * 0.1f;
    cv.Line(x0, py(v), x1, py(v), kGrid, 1);
    cv.Write(x0 - 8, py(v) + 5, Format("%.1f", v), 13, kAxis, 1);
  }
  for (int d = 0; d <= 90; d += 10) {
    cv.Line(px(float(d)), y0, px(float(d)), y1, kGrid, 1);
    cv.Write(px(float(d)), y0 + 20, std::to_string(d) + "\xb0", 13, kAxis, 0.5f);
  }
  cv.Line(x0, y0, x1, y0, kAxis, 2);
  cv.Line(x0, y0, x0, y1, kAxis, 2);
  cv.Write((x0 + x1) / 2, y0 + 44, "angle of wo from the normal", 15, Vec3(0), 0.5f);
  cv.Write(x0 - 60, y1 - 14, "albedo", 15);
  auto curve = [&](auto value, Vec3 color) {
    for (size_t d = 0; d + 1 < albedo.size(); ++d)
      cv.Line(px(float(d)), py(value(albedo[d])), px(float(d + 1)), py(value(albedo[d + 1])), color, 2.5f);
  };
  curve([](const Albedo& a) { return Average(a.reflected); }, kReflectColor);
  curve([](const Albedo& a) { return Average(a.transmitted); }, kTransmitColor);
  curve([](const Albedo& a) { return Average(a.delta); }, kDeltaColor);
  curve([](const Albedo& a) { return Average(a.Total()); }, kTotalColor);
  float lx = x0 + 20;
  for (auto [name, color] : {std::pair<const char*, Vec3>{"total", kTotalColor},
                             {"reflected", kReflectColor},
                             {"transmitted (diffuse + refracted)", kTransmitColor},
                             {"delta Td", kDeltaColor}}) {
    cv.Line(lx, y0 - 30, lx + 30, y0 - 30, color, 3);
    cv.Write(lx + 38, y0 - 25, name, 14);
    lx += 60 + cv.TextWidth(name, 14);
  }
  WritePng(path, cv.image);
}

int RunPlot(const Material& m, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(FileLoc{dir}, "cannot create the output folder: " + ec.message());
  std::string base = dir + "/" + MaterialTypeName(m.type);
  PlotPolar(m, base + "_polar.png");
  PlotHemisphere(m, base + "_hemisphere.png");
  PlotFurnace(m, base + "_furnace.png");
  std::printf("wrote %s_polar.png, %s_hemisphere.png, %s_furnace.png\n", base.c_str(), base.c_str(), base.c_str());
  return 0;
}

int RunTable(const std::string& path, int n) {
  std::string text = SingleScatteringTableHeader(n);
  std::ofstream out(path);
  if (!out) throw Error(FileLoc{path}, "cannot write the table");
  out << text;
  std::printf("wrote %s\n", path.c_str());
  return 0;
}

}  // namespace

CommandRunner AddBsdfCommand(CLI::App& app) {
  auto* command = app.add_subcommand("bsdf", "Evaluate, measure and plot the material BSDFs");
  command->require_subcommand(1);
  auto options = std::make_shared<GlobalOptions>();
  AddGlobalOptions(command, options.get());
  struct Settings {
    std::vector<std::string> params;
    std::string wo = "30,0", wi = "150,0", out;
    bool json = false;
    int64_t samples = 100000;
    int table_n = 64;
  };
  auto s = std::make_shared<Settings>();
  auto add_params = [s](CLI::App* sub) {
    sub->add_option("--param", s->params, "Material parameter key=value (see src/bsdf/params.h), repeatable");
  };
  auto* eval = command->add_subcommand("eval", "Print every lobe of f(wo, wi) and the total");
  eval->add_option("--wo", s->wo, "THETA,PHI of wo in degrees")->capture_default_str();
  eval->add_option("--wi", s->wi, "THETA,PHI of wi in degrees (THETA > 90: far side)")->capture_default_str();
  eval->add_flag("--json", s->json, "Print JSON");
  add_params(eval);
  auto* furnace = command->add_subcommand("furnace", "Albedo (reflected, transmitted, delta, total) for 0..89 degrees");
  furnace->add_option("--samples", s->samples, "Samples per angle")->check(CLI::Range(int64_t(64), int64_t(1) << 32));
  furnace->add_flag("--json", s->json, "Print JSON");
  add_params(furnace);
  auto* plot = command->add_subcommand("plot", "Write PNG plots of the lobes into a folder");
  plot->add_option("--out", s->out, "Output folder")->required();
  add_params(plot);
  auto* table = command->add_subcommand("table", "Regenerate the single-scattering albedo table header");
  table->add_option("--out", s->out, "Header to write")->required();
  table->add_option("--n", s->table_n, "n x n samples per entry")->check(CLI::Range(4, 1024))->capture_default_str();
  return [=]() -> int {
    ApplyGlobalOptions(*options);
    if (table->parsed()) return RunTable(s->out, s->table_n);
    Material m = ParseMaterial(s->params);
    if (eval->parsed()) return RunEval(m, ParseDirection("--wo", s->wo), ParseDirection("--wi", s->wi), s->json);
    if (furnace->parsed()) return RunFurnace(m, ChooseBackend(options->backend.c_str()), s->samples, s->json);
    return RunPlot(m, s->out);
  };
}

}  // namespace sheer
