// The woven cloth BSDF (DESIGN.md section 4), lobe by lobe. Our reconstruction of the source's
// Eq. (1)-(5); docs/model.md explains every term. Directions are in the local shading frame
// (normal = +z, x along the warp, y along the weft); each lobe expects wo.z >= 0 (the caller
// flips both directions for the back side).
#pragma once

#include "bsdf/material.h"
#include "bsdf/microfacet.h"
#include "bsdf/single_scattering.h"

namespace sheer {

// The yarn's GGX alpha = r^2 and index, clamped to the tabulated range.
SHEER_CPU_GPU inline float WovenRoughness(const Material& m) {
  return Clamp(m.roughness, kSsRoughnessMin, kSsRoughnessMax);
}
SHEER_CPU_GPU inline float WovenAlpha(const Material& m) {
  float r = WovenRoughness(m);
  return r * r;
}
SHEER_CPU_GPU inline float WovenEta(const Material& m) { return Clamp(m.ior, kSsEtaMin, kSsEtaMax); }

namespace detail {
// One yarn family's open fraction: max(0, 1 - d sqrt(1 + s^2 slope^2)).
SHEER_CPU_GPU inline float OpenFraction(float cover, float thickness_ratio, float along, float cos_theta) {
  if (cover <= 0) return 1;
  float c = FMax(fabsf(cos_theta), 1e-7f);
  float slope = thickness_ratio * along / c;
  return FMax(0.0f, 1 - cover * sqrtf(1 + slope * slope));
}
}  // namespace detail

// Openness O(w): the fraction of the cloth seen through the gaps between the yarns along w.
// k_t = O(+z) = (1 - d_w)(1 - d_f).
SHEER_CPU_GPU inline float Openness(const WovenParams& p, Vec3 w) {
  return detail::OpenFraction(p.warp_cover, p.thickness_ratio, w.x, w.z) *
         detail::OpenFraction(p.weft_cover, p.thickness_ratio, w.y, w.z);
}

// Through-yarn transmittance Tb(w) = Tb0^(1/|w.z|) (L_p: light crossing a yarn unscattered).
SHEER_CPU_GPU inline Vec3 ThroughYarn(const WovenParams& p, Vec3 w) {
  float e = 1 / FMax(fabsf(w.z), 1e-7f);
  if (p.tb0.x == p.tb0.y && p.tb0.y == p.tb0.z) return Vec3(powf(p.tb0.x, e));
  return Vec3(powf(p.tb0.x, e), powf(p.tb0.y, e), powf(p.tb0.z, e));
}

// Delta transmission Td(w) = O(w) + (1 - O(w)) Tb(w): light going straight through (wi = -wo),
// between the yarns (L_direct) or through them (L_p).
SHEER_CPU_GPU inline Vec3 DeltaTransmission(const WovenParams& p, Vec3 w) {
  float o = Openness(p, w);
  return Vec3(o) + ThroughYarn(p, w) * (1 - o);
}

// The share of light that meets the yarn and scatters: S = min(1 - Td(wo), 1 - Td(wi)).
SHEER_CPU_GPU inline Vec3 ScatteringShare(const WovenParams& p, Vec3 wo, Vec3 wi) {
  return Min(Vec3(1) - DeltaTransmission(p, wo), Vec3(1) - DeltaTransmission(p, wi));
}

// What the woven BSDF computes from wo alone (and the material), once per shading point for
// every light: 1 - Td(wo), Smith's Lambda(wo), the body lobe's 1 - E_ss(wo) and pi (1 - E_avg),
// and the yarn's (r, eta) cell of the E_ss table.
struct WovenOutgoing {
  Vec3 wo;
  float alpha = 0, eta = 0, f0 = 0;
  SsCell cell;
  Vec3 open_o;          // 1 - Td(wo)
  float lambda_o = 0;   // Lambda(wo)
  float lost_o = 0;     // max(0, 1 - E_ss(wo))
  float body_norm = 0;  // pi (1 - E_avg)
};

SHEER_CPU_GPU inline WovenOutgoing MakeWovenOutgoing(const Material& m, Vec3 wo) {
  WovenOutgoing o;
  o.wo = wo;
  float r = WovenRoughness(m);
  o.alpha = WovenAlpha(m);
  o.eta = WovenEta(m);
  o.f0 = F0FromIor(o.eta);
  o.open_o = Vec3(1) - DeltaTransmission(m.woven, wo);
  o.lambda_o = SmithLambda(wo, o.alpha);
  o.cell = MakeSsCell(r, o.eta);
  o.lost_o = FMax(0.0f, 1 - TabulatedSingleScattering(wo.z, o.cell));
  o.body_norm = kPi * (1 - TabulatedAverageSingleScattering(o.cell));
  return o;
}

// Glossy reflection off the yarn surface: fR = F(wo.h) D(h) G2(wo, wi) / (4 |wo.z| |wi.z|).
SHEER_CPU_GPU inline float GlossyReflection(const WovenOutgoing& o, Vec3 wi) {
  Vec3 wo = o.wo;
  if (wo.z <= 0 || wi.z <= 0) return 0;
  Vec3 h = wo + wi;
  if (LengthSquared(h) == 0) return 0;
  h = Normalize(h);
  float f = SchlickFresnel(o.f0, Dot(wo, h));
  float g2 = 1 / (1 + o.lambda_o + SmithLambda(wi, o.alpha));
  return f * GgxD(h, o.alpha) * g2 / (4 * wo.z * wi.z);
}
SHEER_CPU_GPU inline float GlossyReflection(const Material& m, Vec3 wo, Vec3 wi) {
  return GlossyReflection(MakeWovenOutgoing(m, wo), wi);
}

// The direction inside the yarn that leaves through the flat far side as wi (wi.z < 0).
SHEER_CPU_GPU inline Vec3 InternalDirection(Vec3 wi, float eta) {
  float sin2 = FMax(0.0f, 1 - wi.z * wi.z) / (eta * eta);
  return Vec3(wi.x / eta, wi.y / eta, -sqrtf(FMax(0.0f, 1 - sin2)));
}

// Eq. (2) as a thin sheet: enter through the rough yarn surface (Walter et al. 2007), leave through
// the far side, with Walter's n2^2 radiance factor undone on exit. wi.z < 0.
// fT = (1 - F(wi.z)) (wo.h)|t.h| / (|wo.z||t.z|) (1 - F(wo.h)) G2(wo, t) D(h) / (wo.h + eta t.h)^2.
SHEER_CPU_GPU inline float RefractedTransmission(const WovenOutgoing& o, Vec3 wi) {
  Vec3 wo = o.wo;
  if (wo.z <= 0 || wi.z >= 0) return 0;
  float eta = o.eta;
  Vec3 t = InternalDirection(wi, eta);
  Vec3 h = wo + t * eta;
  if (LengthSquared(h) == 0) return 0;
  h = Normalize(h);
  if (h.z < 0) h = -h;
  float cos_oh = Dot(wo, h), cos_th = Dot(t, h);
  if (cos_oh <= 0 || cos_th >= 0) return 0;
  float denom = cos_oh + eta * cos_th;
  float g2 = 1 / (1 + o.lambda_o + SmithLambda(t, o.alpha));
  float walter =
      cos_oh * -cos_th / (wo.z * -t.z) * (1 - SchlickFresnel(o.f0, cos_oh)) * g2 * GgxD(h, o.alpha) / (denom * denom);
  return (1 - SchlickFresnel(o.f0, wi.z)) * walter;
}
SHEER_CPU_GPU inline float RefractedTransmission(const Material& m, Vec3 wo, Vec3 wi) {
  return RefractedTransmission(MakeWovenOutgoing(m, wo), wi);
}

// Body scattering: the energy single scattering loses, 1 - E_ss, returned as a reciprocal lobe
// (1 - E_ss(wo))(1 - E_ss(wi)) / (pi (1 - E_avg)), reflected with weight 1 - t_ms and transmitted
// with weight t_ms. For every wo its albedo is exactly 1 - E_ss(wo).
SHEER_CPU_GPU inline float BodyScattering(const Material& m, const WovenOutgoing& o, Vec3 wi) {
  if (o.wo.z <= 0 || wi.z == 0) return 0;
  if (o.body_norm <= 1e-6f) return 0;
  float lost_i = FMax(0.0f, 1 - TabulatedSingleScattering(fabsf(wi.z), o.cell));
  float side = wi.z > 0 ? 1 - m.woven.t_ms : m.woven.t_ms;
  return o.lost_o * lost_i * side / o.body_norm;
}
SHEER_CPU_GPU inline float BodyScattering(const Material& m, Vec3 wo, Vec3 wi) {
  return BodyScattering(m, MakeWovenOutgoing(m, wo), wi);
}

// The non-delta woven BSDF S [c_s fR + c_t fT + c_ms fms] (wo.z >= 0). Lobe colours: the surface
// reflection stays white (c_s = 1); light that enters the yarn takes its colour (c_t = c_ms = colour).
// With colour 1 every lobe keeps its full energy.
SHEER_CPU_GPU inline Vec3 EvalWoven(const Material& m, const WovenOutgoing& o, Vec3 wi) {
  Vec3 share = Min(o.open_o, Vec3(1) - DeltaTransmission(m.woven, wi));
  if (MaxComponent(share) <= 0) return Vec3(0);
  float body = BodyScattering(m, o, wi);
  if (wi.z > 0) return share * (Vec3(GlossyReflection(o, wi)) + m.color * body);
  return share * m.color * (RefractedTransmission(o, wi) + body);
}
SHEER_CPU_GPU inline Vec3 EvalWoven(const Material& m, Vec3 wo, Vec3 wi) {
  return EvalWoven(m, MakeWovenOutgoing(m, wo), wi);
}

// Every term of the woven BSDF at one pair of directions (wo.z >= 0), for tools and tests.
struct WovenTerms {
  float openness = 0;                                // O(wo)
  Vec3 through_yarn;                                 // Tb(wo)
  Vec3 delta;                                        // Td(wo), the weight of the straight-through lobe
  Vec3 share;                                        // S
  float reflection = 0, transmission = 0, body = 0;  // fR, fT, fms (white)
  Vec3 f;                                            // S [c_s fR + c_t fT + c_ms fms]
};

SHEER_CPU_GPU inline WovenTerms EvalWovenTerms(const Material& m, Vec3 wo, Vec3 wi) {
  WovenTerms terms;
  terms.openness = Openness(m.woven, wo);
  terms.through_yarn = ThroughYarn(m.woven, wo);
  terms.delta = DeltaTransmission(m.woven, wo);
  terms.share = ScatteringShare(m.woven, wo, wi);
  terms.reflection = GlossyReflection(m, wo, wi);
  terms.transmission = RefractedTransmission(m, wo, wi);
  terms.body = BodyScattering(m, wo, wi);
  terms.f = EvalWoven(m, wo, wi);
  return terms;
}

// Lobe selection probabilities for sampling, from the lobes' approximate albedos at wo.
struct WovenLobeWeights {
  float delta = 0, reflection = 0, transmission = 0, body = 0;
};

SHEER_CPU_GPU inline WovenLobeWeights WovenSamplingWeights(const Material& m, Vec3 wo) {
  float r = WovenRoughness(m), eta = WovenEta(m);
  Vec3 td = DeltaTransmission(m.woven, wo);
  Vec3 share = Vec3(1) - td;
  float e_ss = TabulatedSingleScattering(wo.z, r, eta);
  float e_r = Clamp(TabulatedReflection(wo.z, r, eta), 0.0f, e_ss), e_t = e_ss - e_r;
  WovenLobeWeights w;
  w.delta = Average(td);
  w.reflection = Average(share) * e_r;
  w.transmission = Average(share * m.color) * e_t;
  w.body = Average(share * m.color) * FMax(0.0f, 1 - e_ss);
  float sum = w.delta + w.reflection + w.transmission + w.body;
  if (sum <= 0) return WovenLobeWeights{};
  w.delta /= sum;
  w.reflection /= sum;
  w.transmission /= sum;
  w.body /= sum;
  return w;
}

// Density of the non-delta lobes' sampling at wi (wo.z >= 0), in solid angle.
SHEER_CPU_GPU inline float WovenPdf(const Material& m, Vec3 wo, Vec3 wi) {
  if (wo.z <= 0 || wi.z == 0) return 0;
  WovenLobeWeights w = WovenSamplingWeights(m, wo);
  float alpha = WovenAlpha(m);
  float pdf = 0;
  if (wi.z > 0) {
    Vec3 h = wo + wi;
    if (w.reflection > 0 && LengthSquared(h) > 0) {
      h = Normalize(h);
      pdf += w.reflection * VisibleNormalPdf(wo, h, alpha) / (4 * Dot(wo, h));
    }
    pdf += w.body * (1 - m.woven.t_ms) * wi.z * kInvPi;
  } else {
    float eta = WovenEta(m);
    Vec3 t = InternalDirection(wi, eta);
    Vec3 h = wo + t * eta;
    if (w.transmission > 0 && LengthSquared(h) > 0) {
      h = Normalize(h);
      if (h.z < 0) h = -h;
      float cos_oh = Dot(wo, h), cos_th = Dot(t, h);
      if (cos_oh > 0 && cos_th < 0) {
        float denom = cos_oh + eta * cos_th;
        pdf += w.transmission * VisibleNormalPdf(wo, h, alpha) * -cos_th * -wi.z / (denom * denom * -t.z);
      }
    }
    pdf += w.body * m.woven.t_ms * -wi.z * kInvPi;
  }
  return pdf;
}

// Samples one lobe (wo.z >= 0): returns false where the sample fails. `delta` set for the
// straight-through lobe, whose wi is -wo.
SHEER_CPU_GPU inline bool SampleWovenDirection(const Material& m, Vec3 wo, float u0, float u1, float u2, Vec3* wi,
                                               bool* delta) {
  WovenLobeWeights w = WovenSamplingWeights(m, wo);
  *delta = false;
  float alpha = WovenAlpha(m);
  if (u0 < w.delta) {
    *delta = true;
    *wi = -wo;
    return w.delta > 0;
  }
  u0 -= w.delta;
  if (u0 < w.reflection) {
    Vec3 h = SampleVisibleNormal(wo, alpha, u1, u2);
    *wi = Reflect(wo, h);
    return wi->z > 0;
  }
  u0 -= w.reflection;
  if (u0 < w.transmission) {
    float eta = WovenEta(m);
    Vec3 h = SampleVisibleNormal(wo, alpha, u1, u2);
    Vec3 t;
    if (!Refract(wo, h, eta, &t) || t.z >= 0) return false;
    float sin2 = eta * eta * (t.x * t.x + t.y * t.y);
    if (sin2 >= 1) return false;
    *wi = Vec3(eta * t.x, eta * t.y, -sqrtf(1 - sin2));
    return true;
  }
  if (w.body <= 0) return false;
  u0 -= w.transmission;
  float transmit = m.woven.t_ms;
  Vec3 d = SampleCosineHemisphere(u1, u2);
  if (u0 < w.body * transmit) d.z = -d.z;
  *wi = d;
  return d.z != 0;
}

}  // namespace sheer
