// The cloth's kernels in AVX-512 lanes (lanes.cpp takes them first where the CPU has AVX-512 F):
// runs of consecutive constraints sixteen at a time, stretch along the rod (every second particle
// joined to the next) sixteen constraints at a time, the prediction and the finish sixteen
// particles, the aerodynamic forces sixteen cells at a time. Each lane does the scalar kernel's
// float operations in their order (this unit is built without fused multiply-adds), so the
// positions and forces are the scalar ones bit for bit.
#include "cloth/cloth_impl.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>

SHEER_TARGET_BEGIN("avx512f")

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

Particles16 Splat(Vec3 v) { return {_mm512_set1_ps(v.x), _mm512_set1_ps(v.y), _mm512_set1_ps(v.z)}; }
__m512 Dot(const Particles16& a, const Particles16& b) {
  return _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(a.x, b.x), _mm512_mul_ps(a.y, b.y)), _mm512_mul_ps(a.z, b.z));
}

// Whether a lane's particle is inside a grown collider, where PushOut moves it (a NaN lane counts
// as inside: PushOut's tests all fail for it too).
__mmask16 InsideCollider(const Collider& k, const Particles16& p) {
  if (k.type == Collider::kSphere) {
    Particles16 d = Sub(p, Splat(k.center));
    return _mm512_cmp_ps_mask(Dot(d, d), _mm512_set1_ps(k.radius * k.radius), _CMP_NGE_UQ);
  }
  __mmask16 outside = _mm512_cmp_ps_mask(p.x, _mm512_set1_ps(k.lo.x), _CMP_LE_OQ) |
                      _mm512_cmp_ps_mask(p.y, _mm512_set1_ps(k.lo.y), _CMP_LE_OQ) |
                      _mm512_cmp_ps_mask(p.z, _mm512_set1_ps(k.lo.z), _CMP_LE_OQ) |
                      _mm512_cmp_ps_mask(p.x, _mm512_set1_ps(k.hi.x), _CMP_GE_OQ) |
                      _mm512_cmp_ps_mask(p.y, _mm512_set1_ps(k.hi.y), _CMP_GE_OQ) |
                      _mm512_cmp_ps_mask(p.z, _mm512_set1_ps(k.hi.z), _CMP_GE_OQ);
  return __mmask16(~outside);
}

// Stretch along the rod in one window of 32 consecutive particles: lane j's constraint joins
// particles 2 j and 2 j + 1 of it. Pick and put are the permutes between the window's 96 floats
// (six registers) and the lanes.
struct StretchWindow {
  alignas(64) int32_t pick[6][16];        // 2 j's axis c (c < 3) or 2 j + 1's axis c - 3: float f, as f % 32
  uint16_t pick_pair1[6], pick_pair2[6];  // the lanes whose float is in registers 2-3, 4-5
  alignas(64) int32_t put[6][16];         // register q's float 16 q + e: its particle's lane (+16 for 2 j + 1)
  uint16_t put_y[6], put_z[6];            // the floats that are a y, a z
};

constexpr StretchWindow MakeStretchWindow() {
  StretchWindow w{};
  for (int j = 0; j < 16; ++j)
    for (int c = 0; c < 6; ++c) {
      int f = 3 * (c < 3 ? 2 * j : 2 * j + 1) + c % 3;
      w.pick[c][j] = f % 32;
      if (f / 32 == 1) w.pick_pair1[c] = uint16_t(w.pick_pair1[c] | 1u << j);
      if (f / 32 == 2) w.pick_pair2[c] = uint16_t(w.pick_pair2[c] | 1u << j);
    }
  for (int q = 0; q < 6; ++q)
    for (int e = 0; e < 16; ++e) {
      int f = 16 * q + e, particle = f / 3, axis = f % 3;
      w.put[q][e] = particle / 2 + (particle % 2 ? 16 : 0);
      if (axis == 1) w.put_y[q] = uint16_t(w.put_y[q] | 1u << e);
      if (axis == 2) w.put_z[q] = uint16_t(w.put_z[q] | 1u << e);
    }
  return w;
}
constexpr StretchWindow kStretchWindow = MakeStretchWindow();

__m512 PickAxis(const __m512* r, int c) {
  const StretchWindow& w = kStretchWindow;
  __m512i at = _mm512_load_si512(w.pick[c]);
  __m512 v = _mm512_permutex2var_ps(r[0], at, r[1]);
  v = _mm512_mask_mov_ps(v, w.pick_pair1[c], _mm512_permutex2var_ps(r[2], at, r[3]));
  return _mm512_mask_mov_ps(v, w.pick_pair2[c], _mm512_permutex2var_ps(r[4], at, r[5]));
}

// SolveFreeDistance for the sixteen constraints of the window at particle `base` on.
void SolveStretchWindow(Vec3* x, int base, __m512 rest, __m512 k) {
  const StretchWindow& w = kStretchWindow;
  float* f = &x[base].x;
  __m512 r[6];
  for (int q = 0; q < 6; ++q) r[q] = _mm512_loadu_ps(f + 16 * q);
  Particles16 pa = {PickAxis(r, 0), PickAxis(r, 1), PickAxis(r, 2)};
  Particles16 pb = {PickAxis(r, 3), PickAxis(r, 4), PickAxis(r, 5)}, d = Sub(pa, pb);
  __m512 l2 = Dot(d, d);
  __mmask16 apart = _mm512_cmp_ps_mask(l2, _mm512_set1_ps(1e-18f), _CMP_NLT_UQ);  // not l2 < 1e-18
  __m512 l = _mm512_sqrt_ps(l2);
  Particles16 step = Scale(d, _mm512_div_ps(_mm512_mul_ps(k, _mm512_sub_ps(rest, l)), l));
  pa = Select(apart, Add(pa, step), pa);
  pb = Select(apart, Sub(pb, step), pb);
  for (int q = 0; q < 6; ++q) {
    __m512i at = _mm512_load_si512(w.put[q]);
    __m512 v = _mm512_permutex2var_ps(pa.x, at, pb.x);
    v = _mm512_mask_mov_ps(v, w.put_y[q], _mm512_permutex2var_ps(pa.y, at, pb.y));
    _mm512_storeu_ps(f + 16 * q, _mm512_mask_mov_ps(v, w.put_z[q], _mm512_permutex2var_ps(pa.z, at, pb.z)));
  }
}

Particles16 Cross(const Particles16& a, const Particles16& b) {
  return {_mm512_sub_ps(_mm512_mul_ps(a.y, b.z), _mm512_mul_ps(a.z, b.y)),
          _mm512_sub_ps(_mm512_mul_ps(a.z, b.x), _mm512_mul_ps(a.x, b.z)),
          _mm512_sub_ps(_mm512_mul_ps(a.x, b.y), _mm512_mul_ps(a.y, b.x))};
}

// AerodynamicForce(g, cross, vr) * (1 / 3) lane by lane.
Particles16 TriangleForces(const ClothConfig& g, const Particles16& cross, const Particles16& vr) {
  __m512 c2 = Dot(cross, cross), s2 = Dot(vr, vr);
  __mmask16 still = _mm512_cmp_ps_mask(c2, _mm512_setzero_ps(), _CMP_LE_OQ) |
                    _mm512_cmp_ps_mask(s2, _mm512_set1_ps(1e-12f), _CMP_LT_OQ);
  __m512 cl = _mm512_sqrt_ps(c2), s = _mm512_sqrt_ps(s2), vc = Dot(vr, cross);
  __m512 inv = _mm512_div_ps(_mm512_set1_ps(1.0f), _mm512_mul_ps(cl, s));
  __m512 abs_vc = _mm512_abs_ps(vc);
  Particles16 drag = Scale(vr, _mm512_mul_ps(_mm512_set1_ps(g.drag), abs_vc));
  Particles16 lift = Scale(Sub(Scale(cross, s), Scale(vr, _mm512_mul_ps(_mm512_mul_ps(vc, cl), inv))),
                           _mm512_mul_ps(_mm512_mul_ps(_mm512_mul_ps(_mm512_set1_ps(g.lift), vc), s), inv));
  Particles16 f = Scale(Scale(Add(drag, lift), _mm512_set1_ps(-0.25f * kAirDensity)), _mm512_set1_ps(1.0f / 3.0f));
  return Select(still, Splat(Vec3(0.0f)), f);
}

}  // namespace

void CellForces16(const ClothConfig& g, const Vec3* x, const Vec3* v, const float* air_speed, Vec3* force, int c,
                  int r) {
  int i00 = g.Index(c, r), i01 = i00 + g.nx;
  Particles16 x00 = Load16(x, i00), x01 = Load16(x, i01), x10 = Load16(x, i00 + 1), x11 = Load16(x, i01 + 1);
  Particles16 v00 = Load16(v, i00), v01 = Load16(v, i01), v10 = Load16(v, i00 + 1), v11 = Load16(v, i01 + 1);
  Particles16 air = Scale(Splat(g.wind_direction), _mm512_loadu_ps(air_speed + c));
  __m512 third = _mm512_set1_ps(1.0f / 3.0f);
  Particles16 a =
      TriangleForces(g, Cross(Sub(x01, x00), Sub(x10, x00)), Sub(Scale(Add(Add(v00, v01), v10), third), air));
  Particles16 b =
      TriangleForces(g, Cross(Sub(x01, x10), Sub(x11, x10)), Sub(Scale(Add(Add(v10, v01), v11), third), air));
  // Interleaved as the scalar kernel writes them: a0 b0 a1 b1 ... a7 b7, then a8 b8 ... a15 b15
  const __m512i first = _mm512_setr_epi32(0, 16, 1, 17, 2, 18, 3, 19, 4, 20, 5, 21, 6, 22, 7, 23);
  const __m512i second = _mm512_add_epi32(first, _mm512_set1_epi32(8));
  int cell = r * (g.nx - 1) + c;
  for (int half = 0; half < 2; ++half) {
    __m512i at = half == 0 ? first : second;
    Store16(force, 2 * cell + 16 * half,
            {_mm512_permutex2var_ps(a.x, at, b.x), _mm512_permutex2var_ps(a.y, at, b.y),
             _mm512_permutex2var_ps(a.z, at, b.z)});
  }
}

int SolveStretchAlongRun16(Vec3* x, int a, float rest, float k, int count) {
  const __m512 rest16 = _mm512_set1_ps(rest), k16 = _mm512_set1_ps(k);
  int j = 0;
  for (; j + 16 <= count; j += 16) SolveStretchWindow(x, a + 2 * j, rest16, k16);
  return j;
}

void PredictParticles16(const ClothState& s, int i, float m) {
  Particles16 x = Load16(s.x, i), v = Load16(s.v, i), f = Load16(s.force, i);
  __m512 h = _mm512_set1_ps(s.h), w = _mm512_set1_ps(m);
  // vel = v + (m f) h; x_prev = x; x += vel h
  Particles16 vel = Add(v, Scale(Scale(f, w), h));
  Store16(s.x_prev, i, x);
  Store16(s.x, i, Add(x, Scale(vel, h)));
  Store16(s.v, i, vel);
}

bool FinishParticles16(const ClothConfig& g, const ClothState& s, int i, int c, int r) {
  Particles16 p = Load16(s.x, i);
  if (g.tethers) {
    Particles16 anchor = Load16(s.x, c), d = Sub(p, anchor);
    __m512 d2 = Dot(d, d);
    float limit = float(r) * g.dy;
    __mmask16 over = _mm512_cmp_ps_mask(d2, _mm512_set1_ps(limit * limit), _CMP_GT_OQ);
    if (over != 0) p = Select(over, Add(anchor, Scale(d, _mm512_div_ps(_mm512_set1_ps(limit), _mm512_sqrt_ps(d2)))), p);
  }
  for (uint32_t k = 0; k < g.collider_count; ++k)
    if (InsideCollider(s.colliders[k], p) != 0) return false;
  // Larger(a, b) is a > b ? a : b, which is what maxps computes
  p.z = _mm512_max_ps(p.z, _mm512_set1_ps(g.wall_z + kClothMargin));
  p.y = _mm512_max_ps(p.y, _mm512_set1_ps(kClothMargin));
  Store16(s.x, i, p);
  Store16(s.v, i, Scale(Sub(p, Load16(s.x_prev, i)), _mm512_set1_ps(s.inv_h * s.keep)));
  return true;
}

int SolveFreeRun16(Vec3* x, int a, int offset, float rest, float k, int count) {
  const __m512 rest16 = _mm512_set1_ps(rest), k16 = _mm512_set1_ps(k), tiny = _mm512_set1_ps(1e-18f);
  int j = 0;
  for (; j + 16 <= count; j += 16) {
    Particles16 pa = Load16(x, a + j), pb = Load16(x, a + j + offset), d = Sub(pa, pb);
    __m512 l2 = _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(d.x, d.x), _mm512_mul_ps(d.y, d.y)), _mm512_mul_ps(d.z, d.z));
    __mmask16 apart = _mm512_cmp_ps_mask(l2, tiny, _CMP_NLT_UQ);  // not l2 < 1e-18 (NaN goes on, as there)
    __m512 l = _mm512_sqrt_ps(l2);
    Particles16 step = Scale(d, _mm512_div_ps(_mm512_mul_ps(k16, _mm512_sub_ps(rest16, l)), l));
    Store16(x, a + j, Select(apart, Add(pa, step), pa));
    Store16(x, a + j + offset, Select(apart, Sub(pb, step), pb));
  }
  return j;
}

}  // namespace cloth
}  // namespace sheer

SHEER_TARGET_END()

#endif
