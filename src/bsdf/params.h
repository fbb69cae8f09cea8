// Material parameters by name, as users write them in scene JSON files and MTL files.
// JSON: "materials": {"voile": {"type": "woven", "color": [1, 1, 1], "k_t": 0.3}}.
// MTL: the standard keys (Kd, Ks, Ns, Ni, d, illum, Ke) plus these names prefixed with `sheer_`
// (`sheer_type woven`, `sheer_k_t 0.3`).
//
// | key              | values      | range      | meaning                                              |
// |------------------|-------------|------------|------------------------------------------------------|
// | type             | name        |            | lambert, glossy, mirror, glass, woven                 |
// | color            | 1 or 3      | [0, 1]     | albedo, reflectance, glass tint or yarn colour        |
// | specular         | 1 or 3      | [0, 1]     | glossy: GGX reflection weight                         |
// | roughness        | 1           | [0.02, 1]  | GGX roughness r (alpha = r^2)                         |
// | ior              | 1           | [1, 3]     | refractive index n2 (n1 = 1); woven clamps to [1.05,3]|
// | emission         | 1 or 3      | >= 0       | emitted radiance                                      |
// | warp_cover       | 1           | [0, 1)     | woven: d_w = warp yarn density x yarn width           |
// | weft_cover       | 1           | [0, 1)     | woven: d_f = weft yarn density x yarn width           |
// | yarn_density     | 1           | > 0        | woven: yarns per mm (with yarn_width sets both covers)|
// | yarn_width       | 1           | > 0        | woven: yarn width in mm                               |
// | k_t              | 1           | [0, 1]     | woven: direct transmission at normal incidence; sets  |
// |                  |             |            | both covers to 1 - sqrt(k_t)                          |
// | thickness_ratio  | 1           | [0, 10]    | woven: s = yarn thickness / yarn width                |
// | tb0              | 1 or 3      | [0, 1]     | woven: through-yarn transmittance at normal incidence |
// | sigma            | 1 or 3      | >= 0       | woven: optical depth sigma rho d; tb0 = exp(-sigma)   |
// | t_ms             | 1           | [0, 1]     | woven: transmitted share of body scattering           |
// | k_a              | 1           | [0, 1]     | woven: ambient coefficient                            |
#pragma once

#include <string>
#include <vector>

#include "bsdf/material.h"

namespace sheer {

// Parses a material type name; returns false where unknown.
bool ParseMaterialType(const std::string& name, MaterialType* type);
const char* MaterialTypeName(MaterialType type);

// Sets one named parameter. Returns "" on success, else a message ("unknown material parameter
// 'foo'", "roughness must be in [0.02, 1], got 7"). yarn_density and yarn_width take effect once
// both are set.
std::string SetMaterialParameter(Material* material, const std::string& key, const std::vector<float>& values);

// Checks every parameter of a material against its range; returns "" or the first problem.
std::string ValidateMaterial(const Material& material);

// The default woven cloth: a thin white voile.
Material DefaultVoile();

}  // namespace sheer
