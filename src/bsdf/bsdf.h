// The BSDF interface of every material (DESIGN.md section 4). All directions are in the local
// shading frame (normal = +z); wo points toward the eye, wi toward the light. Lambert, glossy and
// woven are two-sided (both directions flip when wo.z < 0); glass treats +z as its outside.
//
//   EvalBsdf             the non-delta part f(wo, wi), without the cosine
//   Specular             the delta lobes a Whitted tracer follows with secondary rays
//   ShadowTransmittance  what a shadow ray crossing the surface keeps (Transmits: anything)
//   AmbientReflectance   the ambient term's reflectance
//   SampleBsdf, PdfBsdf  importance sampling of every lobe (weight = f cos / pdf)
#pragma once

#include "bsdf/material.h"
#include "bsdf/microfacet.h"
#include "bsdf/woven.h"

namespace sheer {

struct SpecularLobes {
  Vec3 reflect_weight, reflect_dir, transmit_weight, transmit_dir;  // weight Vec3(0) where absent
};

struct BsdfSample {
  Vec3 wi;
  Vec3 weight;    // f |wi.z| / pdf; for a delta lobe its weight / its selection probability
  float pdf = 0;  // solid-angle density, or the selection probability of a delta lobe; 0: failed
  bool delta = false;
};

namespace detail {

// Glossy: GGX reflection weighted by `specular` (no Fresnel) over a Lambert base weighted by
// 1 - max(specular), so the albedo never exceeds 1.
SHEER_CPU_GPU inline Vec3 GlossyBase(const Material& m) { return m.color * (1 - MaxComponent(m.specular)); }

SHEER_CPU_GPU inline float GgxReflection(Vec3 wo, Vec3 wi, float alpha) {
  if (wo.z <= 0 || wi.z <= 0) return 0;
  Vec3 h = Normalize(wo + wi);
  return GgxD(h, alpha) * SmithG2(wo, wi, alpha) / (4 * wo.z * wi.z);
}

SHEER_CPU_GPU inline float GlossySpecularProbability(const Material& m) {
  float s = Average(m.specular), d = Average(GlossyBase(m));
  return s + d > 0 ? s / (s + d) : 0;
}

SHEER_CPU_GPU inline float GlossyAlpha(const Material& m) {
  float r = Clamp(m.roughness, 0.02f, 1.0f);
  return r * r;
}

}  // namespace detail

// A material seen from wo at one shading point, for EvalBsdf toward many wi (one per light):
// the two-sided flip and the woven lobes' wo terms, computed once.
struct OutgoingBsdf {
  const Material* m = nullptr;
  Vec3 wo;
  bool flip = false;
  WovenOutgoing woven;
};

SHEER_CPU_GPU inline OutgoingBsdf MakeOutgoingBsdf(const Material& m, Vec3 wo) {
  OutgoingBsdf b;
  b.m = &m;
  b.flip = wo.z < 0;
  b.wo = b.flip ? -wo : wo;
  if (m.type == MaterialType::kWoven) b.woven = MakeWovenOutgoing(m, b.wo);
  return b;
}

// Whether EvalBsdf can be non-zero: false for mirror and glass, whose lobes are all delta.
SHEER_CPU_GPU inline bool HasNonDeltaLobes(const Material& m) {
  return m.type != MaterialType::kMirror && m.type != MaterialType::kGlass;
}

SHEER_CPU_GPU inline Vec3 EvalBsdf(const OutgoingBsdf& b, Vec3 wi) {
  const Material& m = *b.m;
  if (!HasNonDeltaLobes(m)) return Vec3(0);
  Vec3 wo = b.wo;
  if (b.flip) wi = -wi;
  switch (m.type) {
    case MaterialType::kLambert:
      return wi.z > 0 ? m.color * kInvPi : Vec3(0);
    case MaterialType::kGlossy:
      if (wi.z <= 0) return Vec3(0);
      return m.specular * detail::GgxReflection(wo, wi, detail::GlossyAlpha(m)) + detail::GlossyBase(m) * kInvPi;
    case MaterialType::kWoven:
      return EvalWoven(m, b.woven, wi);
    default:
      return Vec3(0);
  }
}

SHEER_CPU_GPU inline Vec3 EvalBsdf(const Material& m, Vec3 wo, Vec3 wi) {
  return EvalBsdf(MakeOutgoingBsdf(m, wo), wi);
}

// Whether Specular can give a lobe of non-zero weight; both are Vec3(0) for every other material.
SHEER_CPU_GPU inline bool HasSpecularLobes(const Material& m) {
  return m.type == MaterialType::kMirror || m.type == MaterialType::kGlass || m.type == MaterialType::kWoven;
}

SHEER_CPU_GPU inline SpecularLobes Specular(const Material& m, Vec3 wo) {
  SpecularLobes lobes;
  if (m.type == MaterialType::kMirror) {
    lobes.reflect_weight = m.color;
    lobes.reflect_dir = Vec3(-wo.x, -wo.y, wo.z);
  } else if (m.type == MaterialType::kGlass) {
    float f = FresnelDielectric(wo.z, m.ior);
    lobes.reflect_weight = Vec3(f);
    lobes.reflect_dir = Vec3(-wo.x, -wo.y, wo.z);
    Vec3 n = wo.z >= 0 ? Vec3(0, 0, 1) : Vec3(0, 0, -1);
    Vec3 t;
    if (f < 1 && Refract(wo, n, wo.z >= 0 ? m.ior : 1 / m.ior, &t)) {
      lobes.transmit_weight = m.color * (1 - f);
      lobes.transmit_dir = t;
    }
  } else if (m.type == MaterialType::kWoven) {
    lobes.transmit_weight = DeltaTransmission(m.woven, wo);
    lobes.transmit_dir = -wo;
  }
  return lobes;
}

// Whether a shadow ray crossing the surface can keep anything: ShadowTransmittance is Vec3(0)
// for every other material, whatever the direction.
SHEER_CPU_GPU inline bool Transmits(const Material& m) {
  return m.type == MaterialType::kWoven || m.type == MaterialType::kGlass;
}

// Glass keeps its tint times 1 - F seen from outside on each crossing (shadow rays do not bend,
// so a pane never shows total internal reflection to them).
SHEER_CPU_GPU inline Vec3 ShadowTransmittance(const Material& m, Vec3 w) {
  if (!Transmits(m)) return Vec3(0);
  if (m.type == MaterialType::kWoven) return DeltaTransmission(m.woven, w);
  return m.color * (1 - FresnelDielectric(fabsf(w.z), m.ior));
}

SHEER_CPU_GPU inline Vec3 AmbientReflectance(const Material& m) {
  switch (m.type) {
    case MaterialType::kLambert:
    case MaterialType::kGlossy:
      return m.color;
    case MaterialType::kWoven:
      return m.color * m.woven.k_a;
    default:
      return Vec3(0);
  }
}

// Density with which SampleBsdf picks wi among its non-delta lobes.
SHEER_CPU_GPU inline float PdfBsdf(const Material& m, Vec3 wo, Vec3 wi) {
  if (!HasNonDeltaLobes(m)) return 0;
  if (wo.z < 0) {
    wo = -wo;
    wi = -wi;
  }
  switch (m.type) {
    case MaterialType::kLambert:
      return wi.z > 0 ? wi.z * kInvPi : 0;
    case MaterialType::kGlossy: {
      if (wi.z <= 0) return 0;
      float p = detail::GlossySpecularProbability(m);
      Vec3 h = Normalize(wo + wi);
      float alpha = detail::GlossyAlpha(m);
      float specular = wo.z > 0 ? VisibleNormalPdf(wo, h, alpha) / (4 * Dot(wo, h)) : 0;
      return p * specular + (1 - p) * wi.z * kInvPi;
    }
    case MaterialType::kWoven:
      return WovenPdf(m, wo, wi);
    default:
      return 0;
  }
}

SHEER_CPU_GPU inline BsdfSample SampleBsdf(const Material& m, Vec3 wo, float u0, float u1, float u2) {
  BsdfSample s;
  if (m.type == MaterialType::kMirror) {
    s.wi = Vec3(-wo.x, -wo.y, wo.z);
    s.weight = m.color;
    s.pdf = 1;
    s.delta = true;
    return s;
  }
  if (m.type == MaterialType::kGlass) {
    SpecularLobes lobes = Specular(m, wo);
    float f = lobes.reflect_weight.x;
    s.delta = true;
    if (u0 < f || lobes.transmit_weight == Vec3(0)) {
      s.wi = lobes.reflect_dir;
      s.pdf = f;
      s.weight = Vec3(1);
    } else {
      s.wi = lobes.transmit_dir;
      s.pdf = 1 - f;
      s.weight = m.color;
    }
    return s;
  }
  float flip = wo.z < 0 ? -1.0f : 1.0f;
  Vec3 wo_up = wo * flip;
  Vec3 wi;
  bool delta = false;
  bool ok = true;
  if (m.type == MaterialType::kWoven) {
    ok = SampleWovenDirection(m, wo_up, u0, u1, u2, &wi, &delta);
    if (ok && delta) {
      WovenLobeWeights w = WovenSamplingWeights(m, wo_up);
      s.wi = -wo;
      s.pdf = w.delta;
      s.weight = DeltaTransmission(m.woven, wo_up) / w.delta;
      s.delta = true;
      return s;
    }
  } else if (m.type == MaterialType::kGlossy && u0 < detail::GlossySpecularProbability(m)) {
    wi = Reflect(wo_up, SampleVisibleNormal(wo_up, detail::GlossyAlpha(m), u1, u2));
    ok = wi.z > 0;
  } else {
    wi = SampleCosineHemisphere(u1, u2);
  }
  if (!ok) return s;
  s.wi = wi * flip;
  s.pdf = PdfBsdf(m, wo, s.wi);
  if (!(s.pdf > 0)) return BsdfSample{};
  s.weight = EvalBsdf(m, wo, s.wi) * (fabsf(s.wi.z) / s.pdf);
  return s;
}

}  // namespace sheer
