// The cloth's runs of free constraints sixteen at a time in AVX-512 lanes (LaneFreeRuns::Run,
// lanes.cpp, where the CPU has AVX-512 F): each lane with SolveFreeDistance's float operations in
// their order (this unit is built without fused multiply-adds), so the positions are the scalar
// solve's bit for bit.
#include "cloth/cloth_impl.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>

#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx512f"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx512f")
#endif

namespace sheer {
namespace cloth {
namespace {

// Sixteen consecutive particles, by axis.
struct Particles16 {
  __m512 x, y, z;
};

// Where the sixteen particles' 48 floats (x0 y0 z0 x1 ...) meet the axes: axis c of particle j is
// float 3 j + c, and float e of the three registers is axis e % 3 of particle e / 3.
struct Layout16 {
  alignas(64) int32_t from[3][16];  // 3 j + c
  alignas(64) int32_t to[3][16];    // the particle e / 3, plus 16 where its axis is y (the second table)
  uint16_t from_last[3], to_z[3];   // the lanes from the third register; the lanes that are a z
};

constexpr Layout16 MakeLayout16() {
  Layout16 l{};
  for (int c = 0; c < 3; ++c)
    for (int j = 0; j < 16; ++j) {
      int f = 3 * j + c, e = 16 * c + j, axis = e % 3;
      l.from[c][j] = f;
      if (f >= 32) l.from_last[c] = uint16_t(l.from_last[c] | 1u << j);
      l.to[c][j] = e / 3 + (axis == 1 ? 16 : 0);
      if (axis == 2) l.to_z[c] = uint16_t(l.to_z[c] | 1u << j);
    }
  return l;
}
constexpr Layout16 kLayout16 = MakeLayout16();

Particles16 Load16(const Vec3* p, int i) {
  static_assert(sizeof(Vec3) == 3 * sizeof(float), "particles are packed");
  const float* f = &p[i].x;
  __m512 r0 = _mm512_loadu_ps(f), r1 = _mm512_loadu_ps(f + 16), r2 = _mm512_loadu_ps(f + 32);
  __m512 axis[3];
  for (int c = 0; c < 3; ++c) {
    __m512i from = _mm512_load_si512(kLayout16.from[c]);
    __m512 v = _mm512_permutex2var_ps(r0, from, r1);
    axis[c] = _mm512_mask_permutexvar_ps(v, kLayout16.from_last[c], from, r2);  // index 32 + n: lane n of r2
  }
  return {axis[0], axis[1], axis[2]};
}

void Store16(Vec3* p, int i, const Particles16& v) {
  float* f = &p[i].x;
  for (int c = 0; c < 3; ++c) {
    __m512i to = _mm512_load_si512(kLayout16.to[c]);
    __m512 r = _mm512_permutex2var_ps(v.x, to, v.y);
    r = _mm512_mask_permutexvar_ps(r, kLayout16.to_z[c], to, v.z);
    _mm512_storeu_ps(f + 16 * c, r);
  }
}

Particles16 Sub(const Particles16& a, const Particles16& b) {
  return {_mm512_sub_ps(a.x, b.x), _mm512_sub_ps(a.y, b.y), _mm512_sub_ps(a.z, b.z)};
}
Particles16 Add(const Particles16& a, const Particles16& b) {
  return {_mm512_add_ps(a.x, b.x), _mm512_add_ps(a.y, b.y), _mm512_add_ps(a.z, b.z)};
}
Particles16 Scale(const Particles16& a, __m512 s) {
  return {_mm512_mul_ps(a.x, s), _mm512_mul_ps(a.y, s), _mm512_mul_ps(a.z, s)};
}
Particles16 Select(__mmask16 m, const Particles16& a, const Particles16& b) {
  return {_mm512_mask_mov_ps(b.x, m, a.x), _mm512_mask_mov_ps(b.y, m, a.y), _mm512_mask_mov_ps(b.z, m, a.z)};
}

}  // namespace

int SolveFreeRun16(Vec3* x, int a, int offset, float rest, float k, int count) {
  const __m512 rest16 = _mm512_set1_ps(rest), k16 = _mm512_set1_ps(k), tiny = _mm512_set1_ps(1e-18f);
  int j = 0;
  for (; j + 16 <= count; j += 16) {
    Particles16 pa = Load16(x, a + j), pb = Load16(x, a + j + offset), d = Sub(pa, pb);
    __m512 l2 = _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(d.x, d.x), _mm512_mul_ps(d.y, d.y)), _mm512_mul_ps(d.z, d.z));
    __mmask16 apart = _mm512_cmp_ps_mask(l2, tiny, _CMP_NLT_UQ);  // not l2 < 1e-18 (NaN goes on, as there)
    __m512 l = _mm512_maskz_sqrt_ps(0xffff, l2);  // (the unmasked form warns in GCC 12)
    Particles16 step = Scale(d, _mm512_div_ps(_mm512_mul_ps(k16, _mm512_sub_ps(rest16, l)), l));
    Store16(x, a + j, Select(apart, Add(pa, step), pa));
    Store16(x, a + j + offset, Select(apart, Sub(pb, step), pb));
  }
  return j;
}

}  // namespace cloth
}  // namespace sheer

#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif

#endif
