// Single-scattering albedo of the woven yarn surface, tabulated offline (`sheer bsdf table`) over
// mu = cos(theta_o), roughness r and index eta: E_ss(mu) = integral of (fR + fT) cos over all wi, and
// E_avg = 2 integral of E_ss(mu) mu dmu. The body scattering lobe fms returns the energy 1 - E_ss that
// single scattering loses (Kulla and Conty 2017). A coarser table of E_R (fR alone) guides sampling.
#pragma once

#include "base/math.h"

namespace sheer {

// Table grid: mu = x^2 with x uniform in [0, 1] (dense near grazing), r uniform, eta - 1 geometric
// (E_ss changes fastest just above eta = 1, where the flat exit starts to reflect totally).
constexpr int kSsMuCount = 32;
constexpr int kSsRoughnessCount = 16;
constexpr int kSsEtaCount = 32;
// The coarser grid of the E_R table, on the same axes.
constexpr int kSsCoarseMuCount = 16;
constexpr int kSsCoarseRoughnessCount = 8;
constexpr int kSsCoarseEtaCount = 8;
constexpr float kSsRoughnessMin = 0.02f, kSsRoughnessMax = 1.0f;
constexpr float kSsEtaMin = 1.05f, kSsEtaMax = 3.0f;

// Node positions on the axes of a grid with `count` nodes.
SHEER_CPU_GPU inline float SsMuNode(int i, int count = kSsMuCount) {
  float x = float(i) / float(count - 1);
  return x * x;
}
SHEER_CPU_GPU inline float SsRoughnessNode(int j, int count = kSsRoughnessCount) {
  return kSsRoughnessMin + (kSsRoughnessMax - kSsRoughnessMin) * float(j) / float(count - 1);
}
SHEER_CPU_GPU inline float SsEtaNode(int k, int count = kSsEtaCount) {
  return 1 + (kSsEtaMin - 1) * powf((kSsEtaMax - 1) / (kSsEtaMin - 1), float(k) / float(count - 1));
}
// Position of eta on the eta axis, in [0, 1].
SHEER_CPU_GPU inline float SsEtaCoordinate(float eta) {
  return logf(FMax(eta - 1, 1e-6f) / (kSsEtaMin - 1)) / logf((kSsEtaMax - 1) / (kSsEtaMin - 1));
}

}  // namespace sheer

#include "bsdf/single_scattering_table.h"

namespace sheer {

namespace detail {

// Cell index and fraction of v on a uniform grid of `count` nodes over [0, 1].
SHEER_CPU_GPU inline void GridCell(float v, int count, int* i, float* frac) {
  float x = Clamp(v, 0.0f, 1.0f) * float(count - 1);
  int c = int(x);
  if (c > count - 2) c = count - 2;
  *i = c;
  *frac = x - float(c);
}

}  // namespace detail

// Where (r, eta) lies on a grid's roughness and index axes: cells and fractions, found once for
// every mu looked up there (the index axis costs a logarithm).
struct SsCell {
  int j = 0, k = 0;
  float fj = 0, fk = 0;
};

SHEER_CPU_GPU inline SsCell MakeSsCell(float r, float eta, int nr = kSsRoughnessCount, int neta = kSsEtaCount) {
  SsCell c;
  detail::GridCell((r - kSsRoughnessMin) / (kSsRoughnessMax - kSsRoughnessMin), nr, &c.j, &c.fj);
  detail::GridCell(SsEtaCoordinate(eta), neta, &c.k, &c.fk);
  return c;
}

namespace detail {

// Trilinear lookup in a [eta][r][mu] table of nmu x nr x neta nodes, at a cell of its grid.
SHEER_CPU_GPU inline float SsLookup(const float* table, float mu, const SsCell& c, int nmu = kSsMuCount,
                                    int nr = kSsRoughnessCount) {
  int i;
  float fi;
  GridCell(sqrtf(Clamp(mu, 0.0f, 1.0f)), nmu, &i, &fi);
  float result = 0;
  for (int dk = 0; dk < 2; ++dk)
    for (int dj = 0; dj < 2; ++dj)
      for (int di = 0; di < 2; ++di) {
        float w = (dk ? c.fk : 1 - c.fk) * (dj ? c.fj : 1 - c.fj) * (di ? fi : 1 - fi);
        result += w * table[((c.k + dk) * nr + (c.j + dj)) * nmu + (i + di)];
      }
  return result;
}

SHEER_CPU_GPU inline float SsLookup(const float* table, float mu, float r, float eta, int nmu = kSsMuCount,
                                    int nr = kSsRoughnessCount, int neta = kSsEtaCount) {
  return SsLookup(table, mu, MakeSsCell(r, eta, nr, neta), nmu, nr);
}

// Bilinear lookup in an [eta][r] table, at a cell of the fine grid.
SHEER_CPU_GPU inline float SsLookupAverage(const float* table, const SsCell& c) {
  float result = 0;
  for (int dk = 0; dk < 2; ++dk)
    for (int dj = 0; dj < 2; ++dj)
      result += (dk ? c.fk : 1 - c.fk) * (dj ? c.fj : 1 - c.fj) * table[(c.k + dk) * kSsRoughnessCount + (c.j + dj)];
  return result;
}

}  // namespace detail

// E_ss(mu): the albedo of the single-scattering lobes fR + fT (at a cell of the fine grid).
SHEER_CPU_GPU inline float TabulatedSingleScattering(float mu, const SsCell& c) {
  return detail::SsLookup(SsAlbedoTable(), mu, c);
}
SHEER_CPU_GPU inline float TabulatedSingleScattering(float mu, float r, float eta) {
  return TabulatedSingleScattering(mu, MakeSsCell(r, eta));
}
// E_R(mu): the albedo of fR alone, coarsely (for choosing lobes when sampling).
SHEER_CPU_GPU inline float TabulatedReflection(float mu, float r, float eta) {
  return detail::SsLookup(SsReflectionTable(), mu, r, eta, kSsCoarseMuCount, kSsCoarseRoughnessCount,
                          kSsCoarseEtaCount);
}
// E_avg: the cosine-weighted hemispherical average of E_ss.
SHEER_CPU_GPU inline float TabulatedAverageSingleScattering(const SsCell& c) {
  return detail::SsLookupAverage(SsAverageTable(), c);
}
SHEER_CPU_GPU inline float TabulatedAverageSingleScattering(float r, float eta) {
  return TabulatedAverageSingleScattering(MakeSsCell(r, eta));
}

}  // namespace sheer
