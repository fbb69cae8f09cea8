// The watertight test of a batch of leaf triangles: four at once in SSE on the CPU (x86-64's
// baseline), one at a time on the GPU, where each thread is a lane already. This header is the
// one place that tells the two apart (`__CUDA_ARCH__`); the traversal asks for kLeafBatch
// triangles at a time and never knows which it got.
//
// The four-wide test does the scalar test's float operations in the same order, so its answers
// are bit-identical; a lane where an edge passes exactly through the ray is tested again by the
// scalar test (its double-precision fallback).
#pragma once

#if !defined(__CUDA_ARCH__)
#include <xmmintrin.h>
#endif

#include "kdtree/watertight.h"

namespace sheer {

// The line's crossings of a batch's triangles, by lane.
template <int N>
struct BatchCrossings {
  float t[N], b1[N], b2[N];
};

// One triangle at a time: bit i of the answer is set where the line crosses the triangle
// leaf_tris[refs[i]], whose distance and weights go to lane i of out.
template <class L, int N>
SHEER_CPU_GPU SHEER_INLINE uint32_t LineCrossesTrianglesOneByOne(const WatertightRay& ray, const L& leaf_tris,
                                                                 const uint32_t* refs, int n, BatchCrossings<N>* out) {
  uint32_t crosses = 0;
  for (int i = 0; i < n; ++i)
    if (LineCrossesTriangle(ray, leaf_tris[refs[i]], &out->t[i], &out->b1[i], &out->b2[i])) crosses |= 1u << i;
  return crosses;
}

#if defined(__CUDA_ARCH__)

constexpr int kLeafBatch = 1;

template <class L>
SHEER_CPU_GPU SHEER_INLINE uint32_t LineCrossesTriangles(const WatertightRay& ray, const L& leaf_tris,
                                                         const uint32_t* refs, int n, BatchCrossings<kLeafBatch>* out) {
  return LineCrossesTrianglesOneByOne(ray, leaf_tris, refs, n, out);
}

#else

constexpr int kLeafBatch = 4;

// The same answers as LineCrossesTrianglesOneByOne, for n in [1, 4].
template <class L>
SHEER_CPU_GPU SHEER_INLINE uint32_t LineCrossesTriangles(const WatertightRay& ray, const L& leaf_tris,
                                                         const uint32_t* refs, int n, BatchCrossings<kLeafBatch>* out) {
  if (n == 1 || !ray.valid) return LineCrossesTrianglesOneByOne(ray, leaf_tris, refs, n, out);
  // Vertex components by lane (p[vertex][axis]); lanes past n repeat the last triangle
  const LeafTriangle& t0 = leaf_tris[refs[0]];
  const LeafTriangle& t1 = leaf_tris[refs[1]];
  const LeafTriangle& t2 = leaf_tris[refs[n > 2 ? 2 : 1]];
  const LeafTriangle& t3 = leaf_tris[refs[n > 3 ? 3 : n - 1]];
  __m128 p[3][3];
  for (int vertex = 0; vertex < 3; ++vertex) {
    __m128 r0 = _mm_loadu_ps(t0.v + 3 * vertex), r1 = _mm_loadu_ps(t1.v + 3 * vertex);
    __m128 r2 = _mm_loadu_ps(t2.v + 3 * vertex), r3 = _mm_loadu_ps(t3.v + 3 * vertex);
    _MM_TRANSPOSE4_PS(r0, r1, r2, r3);
    p[vertex][0] = r0;
    p[vertex][1] = r1;
    p[vertex][2] = r2;
  }
  __m128 ox = _mm_set1_ps(ray.ox), oy = _mm_set1_ps(ray.oy), oz = _mm_set1_ps(ray.oz);
  __m128 sx = _mm_set1_ps(ray.sx), sy = _mm_set1_ps(ray.sy), sz = _mm_set1_ps(ray.sz);
  // Vertices relative to the origin, permuted and sheared into ray space
  __m128 az = _mm_sub_ps(p[0][ray.kz], oz), bz = _mm_sub_ps(p[1][ray.kz], oz), cz = _mm_sub_ps(p[2][ray.kz], oz);
  __m128 ax = _mm_sub_ps(_mm_sub_ps(p[0][ray.kx], ox), _mm_mul_ps(sx, az));
  __m128 ay = _mm_sub_ps(_mm_sub_ps(p[0][ray.ky], oy), _mm_mul_ps(sy, az));
  __m128 bx = _mm_sub_ps(_mm_sub_ps(p[1][ray.kx], ox), _mm_mul_ps(sx, bz));
  __m128 by = _mm_sub_ps(_mm_sub_ps(p[1][ray.ky], oy), _mm_mul_ps(sy, bz));
  __m128 cx = _mm_sub_ps(_mm_sub_ps(p[2][ray.kx], ox), _mm_mul_ps(sx, cz));
  __m128 cy = _mm_sub_ps(_mm_sub_ps(p[2][ray.ky], oy), _mm_mul_ps(sy, cz));
  // Scaled barycentric coordinates: mixed signs miss, a zero goes to the scalar test
  __m128 u = _mm_sub_ps(_mm_mul_ps(cx, by), _mm_mul_ps(cy, bx));
  __m128 v = _mm_sub_ps(_mm_mul_ps(ax, cy), _mm_mul_ps(ay, cx));
  __m128 w = _mm_sub_ps(_mm_mul_ps(bx, ay), _mm_mul_ps(by, ax));
  __m128 zero = _mm_setzero_ps();
  __m128 negative = _mm_or_ps(_mm_or_ps(_mm_cmplt_ps(u, zero), _mm_cmplt_ps(v, zero)), _mm_cmplt_ps(w, zero));
  __m128 positive = _mm_or_ps(_mm_or_ps(_mm_cmpgt_ps(u, zero), _mm_cmpgt_ps(v, zero)), _mm_cmpgt_ps(w, zero));
  __m128 on_edge = _mm_or_ps(_mm_or_ps(_mm_cmpeq_ps(u, zero), _mm_cmpeq_ps(v, zero)), _mm_cmpeq_ps(w, zero));
  __m128 det = _mm_add_ps(_mm_add_ps(u, v), w);
  __m128 t_scaled = _mm_add_ps(_mm_add_ps(_mm_mul_ps(u, _mm_mul_ps(sz, az)), _mm_mul_ps(v, _mm_mul_ps(sz, bz))),
                               _mm_mul_ps(w, _mm_mul_ps(sz, cz)));
  __m128 inv_det = _mm_div_ps(_mm_set1_ps(1.0f), det);
  _mm_storeu_ps(out->t, _mm_mul_ps(t_scaled, inv_det));
  _mm_storeu_ps(out->b1, _mm_mul_ps(v, inv_det));
  _mm_storeu_ps(out->b2, _mm_mul_ps(w, inv_det));
  uint32_t lanes = (1u << n) - 1;
  uint32_t mixed = uint32_t(_mm_movemask_ps(_mm_and_ps(negative, positive)));
  uint32_t edge = uint32_t(_mm_movemask_ps(on_edge)) & ~mixed & lanes;
  uint32_t crosses = ~mixed & ~edge & ~uint32_t(_mm_movemask_ps(_mm_cmpeq_ps(det, zero))) & lanes;
  for (int i = 0; edge != 0; ++i, edge >>= 1)
    if ((edge & 1) && LineCrossesTriangle(ray, leaf_tris[refs[i]], &out->t[i], &out->b1[i], &out->b2[i]))
      crosses |= 1u << i;
  return crosses;
}

#endif

}  // namespace sheer
