// The small-node stage's sweep (sweep.h) eight planes at a time in AVX-512 lanes: each plane's
// counts by the vector popcount, its area terms, lower bound and cost with the scalar sweep's float
// operations in the same order (this unit is built without fused multiply-adds), then the planes
// taken in order as the scalar sweep takes them: stop at the first whose bound reaches the best,
// keep each owned plane that beats it.
#include "kdtree/sweep.h"

#include "kdtree/kdtree.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>

#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx512f,avx512dq,avx512vl,avx512vpopcntdq"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx512f,avx512dq,avx512vl,avx512vpopcntdq")
#endif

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

}  // namespace zhou
}  // namespace sheer

#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif

#endif
