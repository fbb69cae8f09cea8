// Materials as tagged values: one plain struct for every kind, no virtual dispatch.
// The woven cloth parameters follow DESIGN.md section 4; defaults describe a thin white voile.
#pragma once

#include "base/math.h"

namespace sheer {

enum class MaterialType : uint32_t {
  kLambert = 0,  // diffuse reflection, colour = albedo
  kGlossy = 1,   // Lambert base plus GGX reflection (specular colour, roughness)
  kMirror = 2,   // perfect mirror, colour = reflectance
  kGlass = 3,    // smooth dielectric with Fresnel, index `ior`
  kWoven = 4,    // the woven cloth BSDF
};

// Woven cloth parameters (DESIGN.md section 4).
// The yarn's roughness r and index n2 are Material::roughness and Material::ior.
struct WovenParams {
  float warp_cover = 0.45f;      // d_w = warp yarn density x yarn width, in [0, 1)
  float weft_cover = 0.45f;      // d_f = weft yarn density x yarn width, in [0, 1)
  float thickness_ratio = 0.6f;  // s = yarn thickness / yarn width, in [0, 10]
  Vec3 tb0 = Vec3(0.55f);        // Tb0 = exp(-sigma rho d): through-yarn transmittance at normal incidence
  float t_ms = 0.5f;             // share of body scattering that is transmitted, in [0, 1]
  float k_a = 0.05f;             // ambient coefficient
};

struct Material {
  MaterialType type = MaterialType::kLambert;
  Vec3 color = Vec3(0.8f);     // diffuse albedo, mirror reflectance, glass tint or yarn colour
  Vec3 specular = Vec3(0.0f);  // glossy: specular colour (GGX reflection weight)
  float roughness = 0.35f;     // glossy, woven: GGX roughness r (alpha = r^2)
  float ior = 1.5f;            // glass, woven: refractive index n2 (n1 = 1)
  Vec3 emission = Vec3(0.0f);  // emitted radiance (area emitters of OBJ files)
  WovenParams woven;
  float yarn_density = 0;  // woven: yarns per mm, when given (sets the covers with yarn_width)
  float yarn_width = 0;    // woven: yarn width in mm, when given
};

}  // namespace sheer
