// Albedo measurements of a material: the white furnace of the tests and `sheer bsdf furnace`, and
// the single-scattering table of the woven lobes (`sheer bsdf table`).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "base/parallel.h"
#include "bsdf/material.h"

namespace sheer {

// Directional albedo for one wo: what the surface returns of unit incident radiance, split by lobe.
struct Albedo {
  Vec3 reflected;    // non-delta lobes on wo's side
  Vec3 transmitted;  // non-delta lobes on the far side
  Vec3 delta;        // delta lobes (mirror, glass, the woven straight-through lobe)
  Vec3 Total() const { return reflected + transmitted + delta; }
};

// Estimates the albedo for each wo with `samples` importance samples of SampleBsdf (deterministic
// seeds, the lobe choice stratified), on backend B.
template <class B>
std::vector<Albedo> MeasureAlbedo(const Material& m, const std::vector<Vec3>& wo, int64_t samples);
// The same on the backend chosen at run time (MeasureAlbedoCuda is the CUDA build's instantiation).
std::vector<Albedo> MeasureAlbedo(BackendKind backend, const Material& m, const std::vector<Vec3>& wo, int64_t samples);
std::vector<Albedo> MeasureAlbedoCuda(const Material& m, const std::vector<Vec3>& wo, int64_t samples);

// Single-scattering albedos E_R, E_T of the woven lobes fR and fT at mu = cos(theta_o), by
// stratified visible-normal sampling with n x n samples.
void SingleScatteringAlbedo(float mu, float roughness, float eta, int n, double* e_r, double* e_t);

// The text of src/bsdf/single_scattering_table.h, computed with n x n samples per entry.
std::string SingleScatteringTableHeader(int n);

}  // namespace sheer
