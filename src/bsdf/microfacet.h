// Microfacet and dielectric building blocks shared by the glossy and woven materials (DESIGN.md
// section 4): Schlick and exact dielectric Fresnel, the GGX distribution, Smith masking, visible-normal
// sampling, reflection and refraction. Directions are in the local shading frame (normal = +z).
#pragma once

#include "base/math.h"

namespace sheer {

// Eq. (4): Schlick's Fresnel with reflectance f0 at normal incidence.
SHEER_CPU_GPU inline float SchlickFresnel(float f0, float cos_theta) {
  float m = Clamp(1 - fabsf(cos_theta), 0.0f, 1.0f);
  float m2 = m * m;
  return f0 + (1 - f0) * m2 * m2 * m;
}

// Normal-incidence reflectance of an interface with relative index eta.
SHEER_CPU_GPU inline float F0FromIor(float eta) {
  float r = (eta - 1) / (eta + 1);
  return r * r;
}

// Exact unpolarised Fresnel reflectance of a smooth dielectric interface. cos_theta_i > 0: the
// light arrives from the outside (index 1) onto the medium of index eta; < 0: from inside.
SHEER_CPU_GPU inline float FresnelDielectric(float cos_theta_i, float eta) {
  cos_theta_i = Clamp(cos_theta_i, -1.0f, 1.0f);
  if (cos_theta_i < 0) {
    eta = 1 / eta;
    cos_theta_i = -cos_theta_i;
  }
  float sin2_t = (1 - cos_theta_i * cos_theta_i) / (eta * eta);
  if (sin2_t >= 1) return 1;
  float cos_t = sqrtf(FMax(0.0f, 1 - sin2_t));
  float r_parallel = (eta * cos_theta_i - cos_t) / (eta * cos_theta_i + cos_t);
  float r_perpendicular = (cos_theta_i - eta * cos_t) / (cos_theta_i + eta * cos_t);
  return 0.5f * (r_parallel * r_parallel + r_perpendicular * r_perpendicular);
}

// Mirror direction of w about n.
SHEER_CPU_GPU inline Vec3 Reflect(Vec3 w, Vec3 n) { return n * (2 * Dot(w, n)) - w; }

// Refracts w (pointing away from the surface, on n's side) into the medium of relative index eta
// (index behind the surface / index on w's side). Returns false on total internal reflection.
SHEER_CPU_GPU inline bool Refract(Vec3 w, Vec3 n, float eta, Vec3* wt) {
  float cos_i = Dot(n, w);
  float sin2_t = FMax(0.0f, 1 - cos_i * cos_i) / (eta * eta);
  if (sin2_t >= 1) return false;
  float cos_t = sqrtf(1 - sin2_t);
  *wt = -w / eta + n * (cos_i / eta - cos_t);
  return true;
}

// Eq. (5): the GGX distribution of normals, alpha = r^2.
SHEER_CPU_GPU inline float GgxD(Vec3 m, float alpha) {
  if (m.z <= 0) return 0;
  float a2 = alpha * alpha;
  float d = m.z * m.z * (a2 - 1) + 1;
  return a2 / (kPi * d * d);
}

// Smith's Lambda for GGX.
SHEER_CPU_GPU inline float SmithLambda(Vec3 w, float alpha) {
  float cos2 = w.z * w.z;
  if (cos2 <= 0) return kInfinity;
  float tan2 = FMax(0.0f, 1 - cos2) / cos2;
  return 0.5f * (sqrtf(1 + alpha * alpha * tan2) - 1);
}

// Eq. (3): Smith masking G1 and height-correlated masking-shadowing G2.
SHEER_CPU_GPU inline float SmithG1(Vec3 w, float alpha) { return 1 / (1 + SmithLambda(w, alpha)); }
SHEER_CPU_GPU inline float SmithG2(Vec3 a, Vec3 b, float alpha) {
  return 1 / (1 + SmithLambda(a, alpha) + SmithLambda(b, alpha));
}

// Density of the normals visible from wo (wo.z > 0): G1(wo) max(0, wo.m) D(m) / wo.z.
SHEER_CPU_GPU inline float VisibleNormalPdf(Vec3 wo, Vec3 m, float alpha) {
  float cos_om = Dot(wo, m);
  if (cos_om <= 0 || wo.z <= 0) return 0;
  return SmithG1(wo, alpha) * cos_om * GgxD(m, alpha) / wo.z;
}

// Samples a GGX normal visible from wo (wo.z > 0) (Heitz 2018).
SHEER_CPU_GPU inline Vec3 SampleVisibleNormal(Vec3 wo, float alpha, float u1, float u2) {
  Vec3 vh = Normalize(Vec3(alpha * wo.x, alpha * wo.y, wo.z));
  float len2 = vh.x * vh.x + vh.y * vh.y;
  Vec3 t1 = len2 > 0 ? Vec3(-vh.y, vh.x, 0) / sqrtf(len2) : Vec3(1, 0, 0);
  Vec3 t2 = Cross(vh, t1);
  float r = sqrtf(u1);
  float phi = 2 * kPi * u2;
  float p1 = r * cosf(phi);
  float p2 = r * sinf(phi);
  float s = 0.5f * (1 + vh.z);
  p2 = (1 - s) * sqrtf(FMax(0.0f, 1 - p1 * p1)) + s * p2;
  Vec3 nh = t1 * p1 + t2 * p2 + vh * sqrtf(FMax(0.0f, 1 - p1 * p1 - p2 * p2));
  return Normalize(Vec3(alpha * nh.x, alpha * nh.y, FMax(1e-6f, nh.z)));
}

// Cosine-weighted direction on the upper hemisphere.
SHEER_CPU_GPU inline Vec3 SampleCosineHemisphere(float u1, float u2) {
  float r = sqrtf(u1);
  float phi = 2 * kPi * u2;
  return Vec3(r * cosf(phi), r * sinf(phi), sqrtf(FMax(0.0f, 1 - u1)));
}

}  // namespace sheer
