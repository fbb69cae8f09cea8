// The CPU's free runs of the cloth's constraint passes (LaneFreeRuns, cloth_impl.h), its finish
// (LaneFinishRow) and its aerodynamic forces (LaneCellForcesRow) in SSE2 lanes: four consecutive
// constraints, particles or cells of a row at once; sixteen at a time first where the CPU has
// AVX-512 (lanes_avx512.cpp), stretch along the rod too.
#include "cloth/cloth_impl.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace sheer {
namespace cloth {

#if defined(__SSE2__)
namespace {

// Four consecutive particles, by axis.
struct Particles4 {
  __m128 x, y, z;
};

// x[i .. i + 4) from their 12 consecutive floats (x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3).
Particles4 Load4(const Vec3* x, int i) {
  static_assert(sizeof(Vec3) == 3 * sizeof(float), "particles are packed");
  const float* f = &x[i].x;
  __m128 m0 = _mm_loadu_ps(f), m1 = _mm_loadu_ps(f + 4), m2 = _mm_loadu_ps(f + 8);
  __m128 x2y2x3y3 = _mm_shuffle_ps(m1, m2, _MM_SHUFFLE(2, 1, 3, 2));
  __m128 y0z0y1z1 = _mm_shuffle_ps(m0, m1, _MM_SHUFFLE(1, 0, 2, 1));
  return {_mm_shuffle_ps(m0, x2y2x3y3, _MM_SHUFFLE(2, 0, 3, 0)),
          _mm_shuffle_ps(y0z0y1z1, x2y2x3y3, _MM_SHUFFLE(3, 1, 2, 0)),
          _mm_shuffle_ps(y0z0y1z1, m2, _MM_SHUFFLE(3, 0, 3, 1))};
}

void Store4(Vec3* x, int i, const Particles4& p) {
  float* f = &x[i].x;
  __m128 xy01 = _mm_unpacklo_ps(p.x, p.y), xy23 = _mm_unpackhi_ps(p.x, p.y);
  __m128 z01xy1 = _mm_shuffle_ps(p.z, xy01, _MM_SHUFFLE(3, 2, 1, 0));  // z0 z1 x1 y1
  __m128 z23xy3 = _mm_shuffle_ps(p.z, xy23, _MM_SHUFFLE(3, 2, 3, 2));  // z2 z3 x3 y3
  _mm_storeu_ps(f, _mm_shuffle_ps(xy01, z01xy1, _MM_SHUFFLE(2, 0, 1, 0)));
  _mm_storeu_ps(f + 4, _mm_shuffle_ps(z01xy1, xy23, _MM_SHUFFLE(1, 0, 1, 3)));
  _mm_storeu_ps(f + 8, _mm_shuffle_ps(z23xy3, z23xy3, _MM_SHUFFLE(1, 3, 2, 0)));
}

__m128 Select(__m128 mask, __m128 a, __m128 b) { return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b)); }
Particles4 Select(__m128 mask, const Particles4& a, const Particles4& b) {
  return {Select(mask, a.x, b.x), Select(mask, a.y, b.y), Select(mask, a.z, b.z)};
}

// Vec3's operations lane by lane, each in the scalar order.
Particles4 Splat(Vec3 v) { return {_mm_set1_ps(v.x), _mm_set1_ps(v.y), _mm_set1_ps(v.z)}; }
Particles4 Add(const Particles4& a, const Particles4& b) {
  return {_mm_add_ps(a.x, b.x), _mm_add_ps(a.y, b.y), _mm_add_ps(a.z, b.z)};
}
Particles4 Sub(const Particles4& a, const Particles4& b) {
  return {_mm_sub_ps(a.x, b.x), _mm_sub_ps(a.y, b.y), _mm_sub_ps(a.z, b.z)};
}
Particles4 Scale(const Particles4& a, __m128 s) { return {_mm_mul_ps(a.x, s), _mm_mul_ps(a.y, s), _mm_mul_ps(a.z, s)}; }
__m128 Dot(const Particles4& a, const Particles4& b) {
  return _mm_add_ps(_mm_add_ps(_mm_mul_ps(a.x, b.x), _mm_mul_ps(a.y, b.y)), _mm_mul_ps(a.z, b.z));
}
Particles4 Cross(const Particles4& a, const Particles4& b) {
  return {_mm_sub_ps(_mm_mul_ps(a.y, b.z), _mm_mul_ps(a.z, b.y)),
          _mm_sub_ps(_mm_mul_ps(a.z, b.x), _mm_mul_ps(a.x, b.z)),
          _mm_sub_ps(_mm_mul_ps(a.x, b.y), _mm_mul_ps(a.y, b.x))};
}

// SolveFreeDistance for particles a + l and a + l + offset, l = 0 .. 3, with its operations lane
// by lane (a lane whose particles coincide keeps them).
void SolveFreeDistance4(Vec3* x, int a, int offset, float rest, float k) {
  Particles4 pa = Load4(x, a), pb = Load4(x, a + offset), d = Sub(pa, pb);
  __m128 l2 = Dot(d, d);
  __m128 apart = _mm_cmpnlt_ps(l2, _mm_set1_ps(1e-18f));
  __m128 l = _mm_sqrt_ps(l2);
  Particles4 step = Scale(d, _mm_div_ps(_mm_mul_ps(_mm_set1_ps(k), _mm_sub_ps(_mm_set1_ps(rest), l)), l));
  Store4(x, a, Select(apart, Add(pa, step), pa));
  Store4(x, a + offset, Select(apart, Sub(pb, step), pb));
}

// Whether a lane's particle is inside a grown collider, where PushOut moves it (a NaN lane
// counts as inside: PushOut's tests all fail for it too).
__m128 InsideCollider(const Collider& k, const Particles4& p) {
  if (k.type == Collider::kSphere) {
    Particles4 d = Sub(p, Splat(k.center));
    return _mm_cmpnge_ps(Dot(d, d), _mm_set1_ps(k.radius * k.radius));
  }
  __m128 below = _mm_or_ps(_mm_or_ps(_mm_cmple_ps(p.x, _mm_set1_ps(k.lo.x)), _mm_cmple_ps(p.y, _mm_set1_ps(k.lo.y))),
                           _mm_cmple_ps(p.z, _mm_set1_ps(k.lo.z)));
  __m128 above = _mm_or_ps(_mm_or_ps(_mm_cmpge_ps(p.x, _mm_set1_ps(k.hi.x)), _mm_cmpge_ps(p.y, _mm_set1_ps(k.hi.y))),
                           _mm_cmpge_ps(p.z, _mm_set1_ps(k.hi.z)));
  __m128 outside = _mm_or_ps(below, above);
  return _mm_xor_ps(outside, _mm_castsi128_ps(_mm_set1_epi32(-1)));
}

// FinishParticle for particles i .. i + 3 (columns c .. c + 3 of row r > 0); false, with nothing
// written, where one of them is inside a collider.
bool FinishParticles4(const ClothConfig& g, const ClothState& s, int i, int c, int r) {
  Particles4 p = Load4(s.x, i);
  if (g.tethers) {
    Particles4 anchor = Load4(s.x, c), d = Sub(p, anchor);
    __m128 d2 = Dot(d, d);
    float limit = float(r) * g.dy;
    __m128 over = _mm_cmpgt_ps(d2, _mm_set1_ps(limit * limit));
    if (_mm_movemask_ps(over) != 0)
      p = Select(over, Add(anchor, Scale(d, _mm_div_ps(_mm_set1_ps(limit), _mm_sqrt_ps(d2)))), p);
  }
  for (uint32_t k = 0; k < g.collider_count; ++k)
    if (_mm_movemask_ps(InsideCollider(s.colliders[k], p)) != 0) return false;
  // Larger(a, b) is a > b ? a : b, which is what maxps computes
  p.z = _mm_max_ps(p.z, _mm_set1_ps(g.wall_z + kClothMargin));
  p.y = _mm_max_ps(p.y, _mm_set1_ps(kClothMargin));
  Store4(s.x, i, p);
  Store4(s.v, i, Scale(Sub(p, Load4(s.x_prev, i)), _mm_set1_ps(s.inv_h * s.keep)));
  return true;
}

// AerodynamicForce(g, cross, vr) * (1 / 3) lane by lane.
Particles4 TriangleForces(const ClothConfig& g, const Particles4& cross, const Particles4& vr) {
  __m128 c2 = Dot(cross, cross), s2 = Dot(vr, vr);
  __m128 still = _mm_or_ps(_mm_cmple_ps(c2, _mm_setzero_ps()), _mm_cmplt_ps(s2, _mm_set1_ps(1e-12f)));
  __m128 cl = _mm_sqrt_ps(c2), s = _mm_sqrt_ps(s2), vc = Dot(vr, cross);
  __m128 inv = _mm_div_ps(_mm_set1_ps(1.0f), _mm_mul_ps(cl, s));
  __m128 abs_vc = _mm_andnot_ps(_mm_set1_ps(-0.0f), vc);
  Particles4 drag = Scale(vr, _mm_mul_ps(_mm_set1_ps(g.drag), abs_vc));
  Particles4 lift = Scale(Sub(Scale(cross, s), Scale(vr, _mm_mul_ps(_mm_mul_ps(vc, cl), inv))),
                          _mm_mul_ps(_mm_mul_ps(_mm_mul_ps(_mm_set1_ps(g.lift), vc), s), inv));
  Particles4 f = Scale(Scale(Add(drag, lift), _mm_set1_ps(-0.25f * kAirDensity)), _mm_set1_ps(1.0f / 3.0f));
  return Select(still, Splat(Vec3(0.0f)), f);
}

// CellForces for cells c .. c + 3 of cell row r: eight forces, the two triangles of each cell in turn.
void CellForces4(const ClothConfig& g, const Vec3* x, const Vec3* v, const float* air_speed, Vec3* force, int c,
                 int r) {
  int i00 = g.Index(c, r), i01 = i00 + g.nx;
  Particles4 x00 = Load4(x, i00), x01 = Load4(x, i01), x10 = Load4(x, i00 + 1), x11 = Load4(x, i01 + 1);
  Particles4 v00 = Load4(v, i00), v01 = Load4(v, i01), v10 = Load4(v, i00 + 1), v11 = Load4(v, i01 + 1);
  __m128 speed = _mm_loadu_ps(air_speed + c);
  Particles4 air = Scale(Splat(g.wind_direction), speed);
  __m128 third = _mm_set1_ps(1.0f / 3.0f);
  Particles4 a =
      TriangleForces(g, Cross(Sub(x01, x00), Sub(x10, x00)), Sub(Scale(Add(Add(v00, v01), v10), third), air));
  Particles4 b =
      TriangleForces(g, Cross(Sub(x01, x10), Sub(x11, x10)), Sub(Scale(Add(Add(v10, v01), v11), third), air));
  // Interleaved as the scalar kernel writes them: a0 b0 a1 b1, then a2 b2 a3 b3
  int cell = r * (g.nx - 1) + c;
  Store4(force, 2 * cell, {_mm_unpacklo_ps(a.x, b.x), _mm_unpacklo_ps(a.y, b.y), _mm_unpacklo_ps(a.z, b.z)});
  Store4(force, 2 * cell + 4, {_mm_unpackhi_ps(a.x, b.x), _mm_unpackhi_ps(a.y, b.y), _mm_unpackhi_ps(a.z, b.z)});
}

// PredictParticle for particles i .. i + 3 of a row r > 0 (every particle free, inverse mass m).
void PredictParticles4(const ClothState& s, int i, float m) {
  Particles4 x = Load4(s.x, i), v = Load4(s.v, i), f = Load4(s.force, i);
  __m128 h = _mm_set1_ps(s.h), w = _mm_set1_ps(m);
  // vel = v + (m f) h; x_prev = x; x += vel h
  Particles4 vel = Add(v, Scale(Scale(f, w), h));
  Store4(s.x_prev, i, x);
  Store4(s.x, i, Add(x, Scale(vel, h)));
  Store4(s.v, i, vel);
}

// Particles c .. c + 3 of row r > 0 (index i) four at a time, else one by one.
void FinishParticlesOf4(const ClothConfig& g, const ClothState& s, int i, int c, int r) {
  if (!FinishParticles4(g, s, i, c, r))
    for (int k = 0; k < 4; ++k) FinishParticle(g, s, i + k, c + k, r);
}

}  // namespace

void LaneFreeRuns::Predict(const ClothConfig& g, const ClothState& s, int r, bool gather) const {
  if (r == 0) {
    PredictRow(g, s, r, gather);
    return;
  }
  int i = g.Index(0, r), c = 0;
  if (gather)
    for (int k = 0; k < g.nx; ++k) s.force[i + k] = GatherForce(g, s.triangle_force, k, r);
  if (ClothLanes16())
    for (; c + 16 <= g.nx; c += 16) PredictParticles16(s, i + c, g.inverse_mass);
  for (; c + 4 <= g.nx; c += 4) PredictParticles4(s, i + c, g.inverse_mass);
  for (; c < g.nx; ++c) PredictParticle(g, s, i + c, r);
}

void LaneCellForcesRow(const ClothConfig& g, const Vec3* x, const Vec3* v, const float* air_speed, Vec3* force, int r) {
  int c = 0;
  if (ClothLanes16())
    for (; c + 16 <= g.nx - 1; c += 16) CellForces16(g, x, v, air_speed, force, c, r);
  for (; c + 4 <= g.nx - 1; c += 4) CellForces4(g, x, v, air_speed, force, c, r);
  for (; c < g.nx - 1; ++c) CellForces(g, x, v, air_speed, force, c, r);
}

void LaneFinishRow(const ClothConfig& g, const ClothState& s, int r) {
  int c = 0, i = g.Index(0, r);
  if (r > 0) {
    if (ClothLanes16())
      for (; c + 16 <= g.nx; c += 16)
        if (!FinishParticles16(g, s, i + c, c, r))
          for (int k = 0; k < 16; k += 4) FinishParticlesOf4(g, s, i + c + k, c + k, r);
    for (; c + 4 <= g.nx; c += 4) FinishParticlesOf4(g, s, i + c, c, r);
  }
  for (; c < g.nx; ++c) FinishParticle(g, s, i + c, c, r);
}

bool ClothLanes16() {
#if defined(__x86_64__) && defined(__GNUC__)
  static const bool lanes = __builtin_cpu_supports("avx512f");
  return lanes;
#else
  return false;
#endif
}

void LaneFreeRuns::Run(Vec3* x, const EdgeColour& e, int offset, int a, int stride, int count) const {
  int j = 0;
  if (stride == 1) {  // consecutive constraints (down, shear), no particle shared
    if (count >= 16 && ClothLanes16()) j = SolveFreeRun16(x, a, offset, e.rest, e.k, count);
    for (; j + 4 <= count; j += 4) SolveFreeDistance4(x, a + j, offset, e.rest, e.k);
  } else if (stride == 2 && offset == 1 && count >= 16 && ClothLanes16()) {  // stretch along the rod
    j = SolveStretchAlongRun16(x, a, e.rest, e.k, count);
  }
  SolveFreeRun(x, e, offset, a + j * stride, stride, count - j);
}

#else

void LaneFreeRuns::Predict(const ClothConfig& g, const ClothState& s, int r, bool gather) const {
  PredictRow(g, s, r, gather);
}

void LaneCellForcesRow(const ClothConfig& g, const Vec3* x, const Vec3* v, const float* air_speed, Vec3* force, int r) {
  for (int c = 0; c < g.nx - 1; ++c) CellForces(g, x, v, air_speed, force, c, r);
}

void LaneFinishRow(const ClothConfig& g, const ClothState& s, int r) {
  for (int c = 0; c < g.nx; ++c) FinishParticle(g, s, g.Index(c, r), c, r);
}

void LaneFreeRuns::Run(Vec3* x, const EdgeColour& e, int offset, int a, int stride, int count) const {
  FreeRuns().Run(x, e, offset, a, stride, count);
}

#endif

}  // namespace cloth
}  // namespace sheer
