// The Zhou build's loops in AVX-512 lanes (zhou_lanes.h). The sweep: eight planes at a time,
// each plane's counts by the vector popcount, its area terms, lower bound and cost with the scalar
// sweep's float operations in the same order (this unit is built without fused multiply-adds),
// then the planes taken in order as the scalar sweep takes them: stop at the first whose bound
// reaches the best, keep each owned plane that beats it. The tally: sixteen boxes at a time, each
// lane's nearest plane and side test as PlanesBelow computes them, then the counts one by one.
#include "kdtree/zhou_lanes.h"

#include "kdtree/kdtree.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>

SHEER_TARGET_BEGIN("avx512f,avx512dq,avx512vl,avx512vpopcntdq")

namespace sheer {
namespace zhou {

void SweepPlanesAvx512(const SweepAxis& a, int begin, int end, SweepBest* best) {
  const __m512i plain = _mm512_set1_epi64(int64_t(a.plain));
  const __m256 two = _mm256_set1_ps(2.0f), lo = _mm256_set1_ps(a.lo), hi = _mm256_set1_ps(a.hi);
  const __m256 face = _mm256_set1_ps(a.face), perimeter = _mm256_set1_ps(a.perimeter);
  const __m256 traversal = _mm256_set1_ps(kTraversalCost), intersect = _mm256_set1_ps(kIntersectCost);
  const __m256 inv_area = _mm256_set1_ps(a.inv_area), bound_scale = _mm256_set1_ps(a.bound);
  for (int k = begin; k < end; k += 8) {
    int n = end - k < 8 ? end - k : 8;
    __mmask8 m = __mmask8((1u << n) - 1);
    __m512i below = _mm512_and_si512(_mm512_maskz_loadu_epi64(m, a.below + k), plain);
    __m512i above = _mm512_and_si512(_mm512_maskz_loadu_epi64(m, a.above + k), plain);
    __mmask8 owned = _mm512_mask_test_epi64_mask(m, _mm512_maskz_loadu_epi64(m, a.owner + k), plain);
    __m512i nb = _mm512_popcnt_epi64(below), na = _mm512_popcnt_epi64(above);
    __m256 nbf = _mm512_cvtepi64_ps(nb), naf = _mm512_cvtepi64_ps(na);
    __m256 s = _mm256_maskz_loadu_ps(m, a.pos + k);
    // 2 (face + perimeter (s - lo)), and the same above
    __m256 area_below = _mm256_mul_ps(two, _mm256_add_ps(face, _mm256_mul_ps(perimeter, _mm256_sub_ps(s, lo))));
    __m256 area_above = _mm256_mul_ps(two, _mm256_add_ps(face, _mm256_mul_ps(perimeter, _mm256_sub_ps(hi, s))));
    __m256 nb_area = _mm256_mul_ps(nbf, area_below);
    __m256 bound = _mm256_add_ps(traversal, _mm256_mul_ps(nb_area, bound_scale));
    __m256 sum = _mm256_add_ps(nb_area, _mm256_mul_ps(naf, area_above));
    __m256 cost = _mm256_add_ps(traversal, _mm256_mul_ps(_mm256_mul_ps(intersect, sum), inv_area));
    alignas(32) float bounds[8], costs[8];
    alignas(64) int64_t nbs[8], nas[8];
    _mm256_store_ps(bounds, bound);
    _mm256_store_ps(costs, cost);
    _mm512_store_epi64(nbs, nb);
    _mm512_store_epi64(nas, na);
    for (int j = 0; j < n; ++j) {
      if (bounds[j] >= best->cost) return;
      if (costs[j] < best->cost && (owned >> j & 1)) *best = {costs[j], k + j, int(nbs[j]), int(nas[j])};
    }
  }
}

namespace {

// PlanesBelow for sixteen values x (their offsets f in bins), or_equal per lane, of one axis.
__m512i PlanesBelow16(const float* planes, __m512 f, __m512 x, __mmask16 or_equal) {
  const __m512 g = _mm512_add_ps(f, _mm512_set1_ps(0.5f));
  __mmask16 above_lo = _mm512_cmp_ps_mask(g, _mm512_setzero_ps(), _CMP_GT_OQ);
  __mmask16 below_hi = _mm512_cmp_ps_mask(g, _mm512_set1_ps(float(kLargeBins)), _CMP_LT_OQ);
  __m512i n = _mm512_maskz_cvttps_epi32(above_lo & below_hi, g);
  n = _mm512_mask_mov_epi32(n, above_lo & ~below_hi, _mm512_set1_epi32(kLargeBins));
  // planes[n]: the first 32 by a two-register permute, the last (+inf) apart
  static_assert(kLargeBins == 32, "two registers of sixteen planes, then the sentinel");
  __m512 p = _mm512_permutex2var_ps(_mm512_loadu_ps(planes), n, _mm512_loadu_ps(planes + 16));
  p = _mm512_mask_mov_ps(p, _mm512_cmpeq_epi32_mask(n, _mm512_set1_epi32(kLargeBins)),
                         _mm512_set1_ps(planes[kLargeBins]));
  __mmask16 side =
      (or_equal & _mm512_cmp_ps_mask(p, x, _CMP_LE_OQ)) | (~or_equal & _mm512_cmp_ps_mask(p, x, _CMP_LT_OQ));
  __m512i below = _mm512_sub_epi32(n, _mm512_set1_epi32(1));
  return _mm512_mask_add_epi32(below, side, below, _mm512_set1_epi32(1));
}

}  // namespace

void TallyBinsAvx512(const BinPlanes& p, const Aabb* boxes, uint32_t begin, uint32_t end, BinTally* t) {
  static_assert(sizeof(Aabb) == 6 * sizeof(float), "a box is its six floats");
  // Face c of box j is float 6 j + c of the sixteen boxes' 96: in register pair (6 j + c) / 32, at
  // (6 j + c) % 32 within it
  __m512i index[6];
  __mmask16 in_pair1[6], in_pair2[6];
  for (int c = 0; c < 6; ++c) {
    __m512i at =
        _mm512_add_epi32(_mm512_mullo_epi32(_mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15),
                                            _mm512_set1_epi32(6)),
                         _mm512_set1_epi32(c));
    index[c] = _mm512_and_si512(at, _mm512_set1_epi32(31));
    __m512i pair = _mm512_srli_epi32(at, 5);
    in_pair1[c] = _mm512_cmpeq_epi32_mask(pair, _mm512_set1_epi32(1));
    in_pair2[c] = _mm512_cmpeq_epi32_mask(pair, _mm512_set1_epi32(2));
  }
  uint32_t k = begin;
  for (; k + 16 <= end; k += 16) {
    const float* f = &boxes[k].lo.x;
    __m512 r[6];
    for (int q = 0; q < 6; ++q) r[q] = _mm512_loadu_ps(f + 16 * q);
    auto face = [&](int c) {
      __m512 v = _mm512_permutex2var_ps(r[0], index[c], r[1]);
      v = _mm512_mask_mov_ps(v, in_pair1[c], _mm512_permutex2var_ps(r[2], index[c], r[3]));
      return _mm512_mask_mov_ps(v, in_pair2[c], _mm512_permutex2var_ps(r[4], index[c], r[5]));
    };
    alignas(64) int32_t below[3][16], not_above[3][16];
    for (int a = 0; a < 3; ++a) {
      __m512 lo = face(a), hi = face(3 + a);
      __m512 low_face = _mm512_set1_ps(p.lo[a]), scale = _mm512_set1_ps(p.scale[a]);
      __mmask16 thick = _mm512_cmp_ps_mask(lo, hi, _CMP_NEQ_UQ);  // lo != hi
      _mm512_store_epi32(below[a],
                         PlanesBelow16(p.planes[a], _mm512_mul_ps(_mm512_sub_ps(lo, low_face), scale), lo, thick));
      _mm512_store_epi32(not_above[a],
                         PlanesBelow16(p.planes[a], _mm512_mul_ps(_mm512_sub_ps(hi, low_face), scale), hi, 0));
    }
    for (int j = 0; j < 16; ++j)
      for (int a = 0; a < 3; ++a) {
        ++t->first_below[a][below[a][j]];
        ++t->first_not_above[a][not_above[a][j]];
      }
  }
  TallyBins(p, boxes, k, end, t);
}

}  // namespace zhou
}  // namespace sheer

SHEER_TARGET_END()

#endif
