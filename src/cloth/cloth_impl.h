// The cloth kernels, written once over the backend B, and ClothSimulation<B> on top of them.
// Included by cloth.cpp (CpuBackend), cloth.cu (CudaBackend) and the tests of the passes.
#pragma once

#include <thrust/copy.h>

#include <cmath>
#include <string>
#include <type_traits>
#include <vector>

#include "base/error.h"
#include "cloth/cloth.h"

namespace sheer {
namespace cloth {

// The particle grid: particle (c, r) is column c along the rod and row r down from it; row 0
// hangs on the rod. Cell (c, r) spans columns c, c + 1 and rows r, r + 1 and holds two triangles
// facing +z at rest: k = 0 is (c, r), (c, r + 1), (c + 1, r); k = 1 is (c + 1, r), (c, r + 1), (c + 1, r + 1).

SHEER_CPU_GPU inline void TriangleVertices(const ClothConfig& g, int t, int* a, int* b, int* c) {
  int cell = t >> 1, rr = int(g.by_cells.Quotient(uint32_t(cell))), cc = cell - rr * (g.nx - 1);
  if ((t & 1) == 0) {
    *a = g.Index(cc, rr);
    *b = g.Index(cc, rr + 1);
    *c = g.Index(cc + 1, rr);
  } else {
    *a = g.Index(cc + 1, rr);
    *b = g.Index(cc, rr + 1);
    *c = g.Index(cc + 1, rr + 1);
  }
}

// The triangles around particle (c, r), in a fixed order: at most six; returns the count.
SHEER_CPU_GPU inline int AdjacentTriangles(const ClothConfig& g, int c, int r, int* tris) {
  const int cell_dc[6] = {0, -1, -1, 0, 0, -1}, cell_dr[6] = {0, 0, 0, -1, -1, -1}, k[6] = {0, 0, 1, 0, 1, 1};
  int n = 0;
  for (int j = 0; j < 6; ++j) {
    int cc = c + cell_dc[j], rr = r + cell_dr[j];
    if (cc < 0 || rr < 0 || cc >= g.nx - 1 || rr >= g.ny - 1) continue;
    tris[n++] = 2 * (rr * (g.nx - 1) + cc) + k[j];
  }
  return n;
}

// Twice the area times the unit normal of triangle t.
SHEER_CPU_GPU inline Vec3 TriangleCross(const ClothConfig& g, const Vec3* x, int t) {
  int a, b, c;
  TriangleVertices(g, t, &a, &b, &c);
  return Cross(x[b] - x[a], x[c] - x[a]);
}

// Inverse mass per axis: the rod's row is fixed, or with sliding rings free along the rod only.
SHEER_CPU_GPU inline Vec3 InverseMass(const ClothConfig& g, int r) {
  if (r > 0) return Vec3(g.inverse_mass);
  return g.sliding_rings ? Vec3(g.inverse_mass, 0, 0) : Vec3(0.0f);
}

SHEER_CPU_GPU inline float Larger(float a, float b) { return a > b ? a : b; }

// Gusts: smooth value noise in [-1, 1] over (time / gust period, position along the rod).
SHEER_CPU_GPU inline float LatticeValue(int i, int j) {
  uint32_t h = uint32_t(i) * 0x8da6b343u ^ uint32_t(j) * 0xd8163841u;
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return float(h >> 8) * (2.0f / 16777216.0f) - 1.0f;
}

SHEER_CPU_GPU inline float GustNoise(float u, float v) {
  float fu = floorf(u), fv = floorf(v);
  int i = int(fu), j = int(fv);
  float su = u - fu, sv = v - fv;
  su = su * su * (3 - 2 * su);
  sv = sv * sv * (3 - 2 * sv);
  float a = LatticeValue(i, j) + su * (LatticeValue(i + 1, j) - LatticeValue(i, j));
  float b = LatticeValue(i, j + 1) + su * (LatticeValue(i + 1, j + 1) - LatticeValue(i, j + 1));
  return a + sv * (b - a);
}

// Width along the rod over which a gust varies (metres).
constexpr float kGustWidth = 0.7f;

// Wind speed (m/s) at a position along the rod: the mean speed times 1 + gust_strength x noise.
SHEER_CPU_GPU inline float AirSpeed(const ClothConfig& g, float along_rod, float time) {
  float gust = GustNoise(time / g.gust_period, along_rod * (1.0f / kGustWidth));
  return g.wind_speed * Larger(0.0f, 1 + g.gust_strength * gust);
}

// Aerodynamic force on a triangle of area A and unit normal n moving at vr relative to the air:
// drag -1/2 rho A C_d |vr.n| vr against the motion and lift -1/2 rho A C_l (|vr| (vr.n) n -
// (vr.n)^2 vr / |vr|) perpendicular to it, both scaling with the area the air sees. Written with
// the triangle's cross product (2 A n) to need one division.
SHEER_CPU_GPU inline Vec3 AerodynamicForce(const ClothConfig& g, Vec3 cross, Vec3 vr) {
  float c2 = LengthSquared(cross), s2 = LengthSquared(vr);
  if (c2 <= 0 || s2 < 1e-12f) return Vec3(0.0f);
  float cl = sqrtf(c2), s = sqrtf(s2), vc = Dot(vr, cross), inv = 1 / (cl * s);
  Vec3 drag = vr * (g.drag * fabsf(vc));
  Vec3 lift = (cross * s - vr * (vc * cl * inv)) * (g.lift * vc * s * inv);
  return (drag + lift) * (-0.25f * kAirDensity);
}

// A collider grown by the collision margin, as the kernels keep it.
inline Collider Grown(Collider k) {
  k.radius = k.radius + kClothMargin;
  k.lo = k.lo - Vec3(kClothMargin);
  k.hi = k.hi + Vec3(kClothMargin);
  return k;
}

// Push a point out of a grown collider.
SHEER_CPU_GPU inline Vec3 PushOut(const Collider& k, Vec3 p) {
  if (k.type == Collider::kSphere) {
    Vec3 d = p - k.center;
    float radius = k.radius, d2 = LengthSquared(d);
    if (d2 >= radius * radius) return p;
    return d2 > 1e-12f ? k.center + d * (radius / sqrtf(d2)) : k.center + Vec3(0, radius, 0);
  }
  Vec3 lo = k.lo, hi = k.hi;
  if (p.x <= lo.x || p.y <= lo.y || p.z <= lo.z || p.x >= hi.x || p.y >= hi.y || p.z >= hi.z) return p;
  // Leave through the nearest face
  int axis = 0;
  bool to_lo = true;
  float best = kInfinity;
  for (int a = 0; a < 3; ++a) {
    if (p[a] - lo[a] < best) best = p[a] - lo[a], axis = a, to_lo = true;
    if (hi[a] - p[a] < best) best = hi[a] - p[a], axis = a, to_lo = false;
  }
  p[axis] = to_lo ? lo[axis] : hi[axis];
  return p;
}

// One colour of distance constraints: edges from particle (c, r) to (c + dc, r + dr) for
// c = c0, c0 + c_step, ... (nc of them) and r = r0, r0 + r_step, ... (nr); no two share a particle.
// k = w / (2 w + alpha) is the correction factor of two free particles (SolveFreeDistance).
struct EdgeColour {
  int c0, r0, c_step, r_step, nc, nr, dc, dr;
  float rest, alpha, k;
};

constexpr int kMaxColours = 16;

// The graph colouring of the grid's constraints: stretch (structural edges) along the rod and down
// the curtain, 2 colours each; shear (both cell diagonals), 2 colours each; bending as distance
// across two cells, 4 colours along each axis. alpha = compliance / h^2 of the stretch and bend
// constraints.
inline int EdgeColours(const ClothConfig& g, float stretch_alpha, float bend_alpha, EdgeColour* out) {
  int n = 0;
  auto add = [&](int c0, int c_end, int c_step, int r0, int r_end, int r_step, int dc, int dr, float rest, bool bend) {
    int nc = c_end > c0 ? (c_end - c0 + c_step - 1) / c_step : 0;
    int nr = r_end > r0 ? (r_end - r0 + r_step - 1) / r_step : 0;
    float alpha = bend ? bend_alpha : stretch_alpha, k = g.inverse_mass / (2 * g.inverse_mass + alpha);
    if (nc > 0 && nr > 0) out[n++] = {c0, r0, c_step, r_step, nc, nr, dc, dr, rest, alpha, k};
  };
  float diagonal = sqrtf(g.dx * g.dx + g.dy * g.dy);
  for (int k = 0; k < 2; ++k) add(k, g.nx - 1, 2, 0, g.ny, 1, 1, 0, g.dx, false);
  for (int k = 0; k < 2; ++k) add(0, g.nx, 1, k, g.ny - 1, 2, 0, 1, g.dy, false);
  for (int k = 0; k < 2; ++k) add(0, g.nx - 1, 1, k, g.ny - 1, 2, 1, 1, diagonal, false);
  for (int k = 0; k < 2; ++k) add(1, g.nx, 1, k, g.ny - 1, 2, -1, 1, diagonal, false);
  for (int k = 0; k < 4; ++k) add(k, g.nx - 2, 4, 0, g.ny, 1, 2, 0, 2 * g.dx, true);
  for (int k = 0; k < 4; ++k) add(0, g.nx, 1, k, g.ny - 2, 4, 0, 2, 2 * g.dy, true);
  return n;
}

// Colours solved in one parallel pass, every pass row by row. Consecutive colours along the rod
// (dr = 0) over the same rows touch only their own row's particles, so a pass can solve them row
// by row, colour after colour within the row, with no barrier between the colours and the same
// result; any other colour is a pass of its own. Passes: stretch along, stretch down (2), the 4
// shear colours, bending along, bending down (4): 12 instead of 16. That suits a few CPU threads,
// for which each pass is a barrier and whose even shares of rows keep each thread on the same
// particles (in its own cache) from pass to pass; a GPU wants many small work items instead: one
// colour per pass, in runs of kChunk constraints of a row.
constexpr int kMaxPassColours = 4;
constexpr int kChunk = 16;

struct ColourPass {
  int count = 0;
  int run = 0;  // constraints per work item along a row
  EdgeColour colour[kMaxPassColours];
};

inline int ColourPasses(const EdgeColour* colours, int colour_count, bool fuse, ColourPass* out) {
  int n = 0;
  for (int i = 0; i < colour_count; ++i) {
    const EdgeColour& e = colours[i];
    ColourPass* last = n > 0 ? &out[n - 1] : nullptr;
    const EdgeColour* f = last ? &last->colour[0] : nullptr;
    bool along = e.dr == 0 && f && f->dr == 0 && f->r0 == e.r0 && f->r_step == e.r_step && f->nr == e.nr;
    if (fuse && along && last->count < kMaxPassColours) {
      last->colour[last->count++] = e;
      last->run = e.nc > last->run ? e.nc : last->run;
      continue;
    }
    ColourPass& p = out[n++];
    p.count = 1;
    p.run = fuse ? e.nc : kChunk;
    p.colour[0] = e;
  }
  return n;
}

// Two free particles of equal mass: the common case, with k = w / (2 w + alpha / h^2).
SHEER_CPU_GPU inline void SolveFreeDistance(Vec3* x, int a, int b, float rest, float k) {
  Vec3 pa = x[a], pb = x[b], d = pa - pb;
  float l2 = LengthSquared(d);
  if (l2 < 1e-18f) return;
  float l = sqrtf(l2), s = k * (rest - l) / l;
  x[a] = pa + d * s;
  x[b] = pb - d * s;
}

// A constraint from the rod's row, whose particles are fixed or slide along the rod only.
SHEER_CPU_GPU inline void SolveRodDistance(const ClothConfig& g, Vec3* x, const EdgeColour& e, int a) {
  int b = a + e.dc + e.dr * g.nx;
  Vec3 pa = x[a], pb = x[b], d = pa - pb;
  float l = Length(d);
  // Sliding rings may bunch up along the rod: their edges resist stretching only
  if (l < 1e-9f || (e.dr == 0 && g.sliding_rings && l < e.rest)) return;
  Vec3 n = d / l;
  Vec3 wa = InverseMass(g, 0) * n, wb = InverseMass(g, e.dr) * n;
  float w = Dot(wa, n) + Dot(wb, n) + e.alpha;
  if (w <= 0) return;
  float dlambda = (e.rest - l) / w;
  x[a] = pa + wa * dlambda;
  x[b] = pb - wb * dlambda;
}

// count constraints of colour e, from particle a on in steps of `stride` particles, none from
// the rod's row. The colour's values are read once: stores to x could alias them.
SHEER_CPU_GPU SHEER_INLINE void SolveFreeRun(Vec3* x, const EdgeColour& e, int offset, int a, int stride, int count) {
  float rest = e.rest, k = e.k;
  for (int j = 0; j < count; ++j, a += stride) SolveFreeDistance(x, a, a + offset, rest, k);
}

// What a solver pass does besides its constraints: before them, predict its particles (after
// gathering their forces when the aerodynamics have just been updated).
constexpr uint32_t kPredict = 1, kGather = 2;

// The state a substep reads and writes, and the substep's constants.
struct ClothState {
  Vec3 *x, *x_prev, *v, *force;
  const Vec3* triangle_force;
  const Collider* colliders;
  float h, inv_h, keep;  // substep, its inverse, velocity kept after damping
};

// Each particle's external force: gravity plus a third of each adjacent triangle's force.
SHEER_CPU_GPU inline Vec3 GatherForce(const ClothConfig& g, const Vec3* triangle_force, int c, int r) {
  int tris[6];
  int n = AdjacentTriangles(g, c, r, tris);
  Vec3 f = g.gravity * g.particle_mass;
  for (int j = 0; j < n; ++j) f += triangle_force[tris[j]];
  return f;
}

// The external forces move the particle (explicit).
SHEER_CPU_GPU SHEER_INLINE void PredictParticle(const ClothConfig& g, const ClothState& s, int i, int r) {
  Vec3 vel = s.v[i] + InverseMass(g, r) * s.force[i] * s.h;
  s.x_prev[i] = s.x[i];
  s.x[i] = s.x[i] + vel * s.h;
  s.v[i] = vel;
}

// Tether, collisions, then the new velocity (with damping) from the position.
SHEER_CPU_GPU SHEER_INLINE void FinishParticle(const ClothConfig& g, const ClothState& s, int i, int c, int r) {
  Vec3* x = s.x;
  if (r == 0) {
    s.v[i] = g.sliding_rings ? (x[i] - s.x_prev[i]) * (s.inv_h * s.keep) : Vec3(0.0f);
    return;
  }
  Vec3 p = x[i];
  // Tether: no farther from the column's particle on the rod than at rest
  if (g.tethers) {
    Vec3 anchor = x[c], d = p - anchor;
    float limit = r * g.dy, d2 = LengthSquared(d);
    if (d2 > limit * limit) p = anchor + d * (limit / sqrtf(d2));
  }
  for (uint32_t k = 0; k < g.collider_count; ++k) p = PushOut(s.colliders[k], p);
  p.z = Larger(p.z, g.wall_z + kClothMargin);
  p.y = Larger(p.y, kClothMargin);
  x[i] = p;
  s.v[i] = (p - s.x_prev[i]) * (s.inv_h * s.keep);
}

// Kernels

// The wind speed per column of cells, for this step's time.
template <class B>
void Gusts(const ClothConfig g, float* air_speed, float time) {
  ParallelFor<B>("cloth.gusts", g.nx - 1,
                 [=] SHEER_CPU_GPU(int64_t c) { air_speed[c] = AirSpeed(g, (float(c) + 0.5f) * g.dx, time); });
}

// A third of each triangle's aerodynamic force, for each of its vertices, for the two triangles
// of cell c of cell row r (its four particles).
SHEER_CPU_GPU SHEER_INLINE void CellForces(const ClothConfig& g, const Vec3* x, const Vec3* v, const float* air_speed,
                                           Vec3* force, int c, int r) {
  int cell = r * (g.nx - 1) + c;
  int i00 = g.Index(c, r), i01 = i00 + g.nx, i10 = i00 + 1, i11 = i01 + 1;
  Vec3 x00 = x[i00], x01 = x[i01], x10 = x[i10], x11 = x[i11];
  Vec3 v00 = v[i00], v01 = v[i01], v10 = v[i10], v11 = v[i11];
  Vec3 air = g.wind_direction * air_speed[c];
  // Triangles (c, r), (c, r + 1), (c + 1, r) and (c + 1, r), (c, r + 1), (c + 1, r + 1)
  Vec3 vr = (v00 + v01 + v10) * (1.0f / 3.0f) - air;
  force[2 * cell] = AerodynamicForce(g, Cross(x01 - x00, x10 - x00), vr) * (1.0f / 3.0f);
  vr = (v10 + v01 + v11) * (1.0f / 3.0f) - air;
  force[2 * cell + 1] = AerodynamicForce(g, Cross(x01 - x10, x11 - x10), vr) * (1.0f / 3.0f);
}

// The CPU's CellForces of a row of cells (lanes.cpp): four neighbouring cells at a time in SSE2
// lanes, each lane with CellForces' float operations in the scalar order.
void LaneCellForcesRow(const ClothConfig& g, const Vec3* x, const Vec3* v, const float* air_speed, Vec3* force, int r);

// Every cell's CellForces, one cell per work item (a GPU's; the CPU takes rows, CpuPhaseWork).
template <class B>
void AerodynamicForces(const ClothConfig g, const Vec3* x, const Vec3* v, const float* air_speed, Vec3* force) {
  ParallelForEven<B>("cloth.aerodynamics", int64_t(g.nx - 1) * (g.ny - 1), [=] SHEER_CPU_GPU(int64_t i) {
    int cell = int(i), r = int(g.by_cells.Quotient(uint32_t(cell)));
    CellForces(g, x, v, air_speed, force, cell - r * (g.nx - 1), r);
  });
}

// Predicts row r's particles, gathering their forces first where the aerodynamics were just updated.
SHEER_CPU_GPU inline void PredictRow(const ClothConfig& g, const ClothState& s, int r, bool gather) {
  for (int c = 0; c < g.nx; ++c) {
    int particle = g.Index(c, r);
    if (gather) s.force[particle] = GatherForce(g, s.triangle_force, c, r);
    PredictParticle(g, s, particle, r);
  }
}

// How a pass solves its colours' runs of free constraints: Run, count constraints from particle
// a in steps of `stride`; and how the first pass predicts a row (Predict). FreeRuns takes them one
// constraint and one particle at a time (SolveFreeRun, PredictRow); the CPU's LaneFreeRuns
// (lanes.cpp) four at a time in SSE2 lanes where they lie side by side in memory (a run of
// consecutive constraints, a row's particles), each lane with the scalar float operations in
// their order, so the positions are the same bit for bit.
struct FreeRuns {
  SHEER_CPU_GPU void Run(Vec3* x, const EdgeColour& e, int offset, int a, int stride, int count) const {
    SolveFreeRun(x, e, offset, a, stride, count);
  }
  SHEER_CPU_GPU void Predict(const ClothConfig& g, const ClothState& s, int r, bool gather) const {
    PredictRow(g, s, r, gather);
  }
};

// Sixteen lanes of AVX-512 (lanes_avx512.cpp), only where ClothLanes16(): the first
// count - count % 16 constraints of a run of consecutive ones (stride 1), returning how many it
// solved; PredictParticle and FinishParticle of particles i .. i + 15 of a row r > 0 (columns
// c .. c + 15), the finish false, with nothing written, where one of them is inside a collider.
bool ClothLanes16();
int SolveFreeRun16(Vec3* x, int a, int offset, float rest, float k, int count);
// The same for a run of stretch along the rod (stride 2, offset 1).
int SolveStretchAlongRun16(Vec3* x, int a, float rest, float k, int count);
void PredictParticles16(const ClothState& s, int i, float m);
bool FinishParticles16(const ClothConfig& g, const ClothState& s, int i, int c, int r);
// CellForces of cells c .. c + 15 of cell row r.
void CellForces16(const ClothConfig& g, const Vec3* x, const Vec3* v, const float* air_speed, Vec3* force, int c,
                  int r);

struct LaneFreeRuns {
  void Run(Vec3* x, const EdgeColour& e, int offset, int a, int stride, int count) const;
  void Predict(const ClothConfig& g, const ClothState& s, int r, bool gather) const;
};

template <class B>
using PassRuns = std::conditional_t<B::kKind == BackendKind::kCpu, LaneFreeRuns, FreeRuns>;

// The CPU's finish of row r (lanes.cpp): four neighbouring particles at a time in SSE2 lanes, each
// lane with FinishParticle's float operations in the scalar order (the same positions bit for
// bit); four with one inside a collider, the rod's row and a row's last few one by one.
void LaneFinishRow(const ClothConfig& g, const ClothState& s, int r);

// Work item i of a pass (a run of p.run constraints of one row, `runs` per row): predicts the
// row's particles first where asked, then solves the pass's colours in order.
template <class R>
SHEER_CPU_GPU SHEER_INLINE void SolveRowItem(const ClothConfig& g, const ClothState& s, const ColourPass& p,
                                             uint32_t extra, int i, int runs, R free_runs) {
  const EdgeColour& first = p.colour[0];
  int row = i / runs, first_j = (i - row * runs) * p.run;
  int r = first.r0 + first.r_step * row;
  if (extra & kPredict) free_runs.Predict(g, s, r, (extra & kGather) != 0);
  for (int k = 0; k < p.count; ++k) {
    const EdgeColour& e = p.colour[k];
    int a = g.Index(e.c0 + e.c_step * first_j, r), count = e.nc - first_j < p.run ? e.nc - first_j : p.run;
    if (r > 0) {
      free_runs.Run(s.x, e, e.dc + e.dr * g.nx, a, e.c_step, count);
      continue;
    }
    if (e.dr == 0 && !g.sliding_rings) continue;  // both ends pinned to the rod: neither moves
    for (int j = 0; j < count; ++j, a += e.c_step) SolveRodDistance(g, s.x, e, a);
  }
}

// A pass's work items (SolveRowItem): runs of p.run constraints, `runs` per row.
SHEER_CPU_GPU inline int RunsPerRow(const ColourPass& p) { return (p.colour[0].nc + p.run - 1) / p.run; }
SHEER_CPU_GPU inline int64_t PassItems(const ColourPass& p) { return int64_t(p.colour[0].nr) * RunsPerRow(p); }

// One pass of distance constraints (ColourPass). A pass with kPredict must cover every row in
// whole rows.
template <class B>
void SolvePass(const ClothConfig g, const ClothState s, const ColourPass p, uint32_t extra) {
  int runs = RunsPerRow(p);
  ParallelForEven<B>("cloth.distance_rows", PassItems(p),
                     [=] SHEER_CPU_GPU(int64_t i) { SolveRowItem(g, s, p, extra, int(i), runs, PassRuns<B>{}); });
}

// Particle i's prediction, after gathering its force when the aerodynamics have just been updated.
SHEER_CPU_GPU SHEER_INLINE void PredictIndex(const ClothConfig& g, const ClothState& s, int64_t i, bool gather) {
  int c, r;
  g.Particle(i, &c, &r);
  if (gather) s.force[i] = GatherForce(g, s.triangle_force, c, r);
  PredictParticle(g, s, int(i), r);
}

// Predict every particle (where the first solver pass does not).
template <class B>
void Predict(const ClothConfig g, const ClothState s, bool gather) {
  ParallelForEven<B>("cloth.predict", int64_t(g.nx) * g.ny,
                     [=] SHEER_CPU_GPU(int64_t i) { PredictIndex(g, s, i, gather); });
}

// Sliding rings: the first ring is anchored at the rod's start; the others stay on the rod, in
// order, at least a quarter of the rest spacing apart. One sequential sweep.
SHEER_CPU_GPU inline void SlideRingsAlongTheRod(const ClothConfig& g, Vec3* x) {
  float gap = 0.25f * g.dx, rod_end = g.rod_start.x + g.rod_length;
  x[0] = g.rod_start;
  for (int c = 1; c < g.nx; ++c) {
    float lo = x[c - 1].x + gap, hi = rod_end - (g.nx - 1 - c) * gap;
    x[c] = Vec3(Clamp(x[c].x, lo, hi), g.rod_start.y, g.rod_start.z);
  }
}

template <class B>
void SlideRings(const ClothConfig g, Vec3* x) {
  ParallelFor<B>("cloth.rings", 1, [=] SHEER_CPU_GPU(int64_t) { SlideRingsAlongTheRod(g, x); });
}

// Finish every particle, one per work item (a GPU's; the CPU takes rows, CpuPhaseWork).
template <class B>
void Finish(const ClothConfig g, const ClothState s) {
  ParallelForEven<B>("cloth.finish", int64_t(g.nx) * g.ny, [=] SHEER_CPU_GPU(int64_t i) {
    int c, r;
    g.Particle(i, &c, &r);
    FinishParticle(g, s, int(i), c, r);
  });
}

// One pass of a step over the curtain, which reads what the pass before wrote (kNone: nothing).
struct Phase {
  enum Kind { kNone, kAerodynamics, kPredict, kSolve, kRings, kFinish };
  Kind kind = kNone;
  int pass = 0;        // kSolve: which ColourPass
  uint32_t extra = 0;  // kSolve: kPredict and kGather; kPredict: kGather
};

// A step's passes in order, the same slots every substep: the aerodynamic forces (on every
// kAerodynamicsInterval-th substep, else nothing); the prediction, unless the first constraint
// pass predicts (fused); the constraint passes; the rings where they slide; the finish.
struct StepPhases {
  int substeps = 0, pass_count = 0, per_substep = 0;
  bool fuse = false, rings = false;
  Divider by_substep;

  static StepPhases Of(const ClothConfig& g, int pass_count, bool fuse) {
    StepPhases l;
    l.substeps = g.substeps;
    l.pass_count = pass_count;
    l.fuse = fuse;
    l.rings = g.sliding_rings;
    l.per_substep = 1 + (fuse ? 0 : 1) + pass_count + (l.rings ? 1 : 0) + 1;
    l.by_substep = Divider::Of(uint32_t(l.per_substep));
    return l;
  }
  int Count() const { return substeps * per_substep; }
  Phase At(int p) const {
    int step = int(by_substep.Quotient(uint32_t(p))), slot = p - step * per_substep;
    bool aerodynamics = step % kAerodynamicsInterval == 0;
    uint32_t gather = aerodynamics ? kGather : 0;
    if (slot == 0) return aerodynamics ? Phase{Phase::kAerodynamics} : Phase{};
    if (!fuse && slot == 1) return {Phase::kPredict, 0, gather};
    int pass = slot - (fuse ? 1 : 2);
    if (pass < pass_count) return {Phase::kSolve, pass, pass == 0 && fuse ? kPredict | gather : 0};
    return rings && pass == pass_count ? Phase{Phase::kRings} : Phase{Phase::kFinish};
  }
};

// A phase on a GPU: one kernel, one work item per particle, cell or run of constraints.
template <class B>
void RunPhase(const ClothConfig& g, const ClothState& s, const ColourPass* passes, const float* air_speed,
              Vec3* triangle_force, const Phase& phase) {
  switch (phase.kind) {
    case Phase::kNone:
      break;
    case Phase::kAerodynamics:
      AerodynamicForces<B>(g, s.x, s.v, air_speed, triangle_force);
      break;
    case Phase::kPredict:
      Predict<B>(g, s, (phase.extra & kGather) != 0);
      break;
    case Phase::kSolve:
      SolvePass<B>(g, s, passes[phase.pass], phase.extra);
      break;
    case Phase::kRings:
      SlideRings<B>(g, s.x);
      break;
    case Phase::kFinish:
      Finish<B>(g, s);
      break;
  }
}

// The phases on the CPU (CpuPhases, one team job a step): rows of cells, particles and
// constraints in lanes (lanes.cpp), each thread the same share of rows from pass to pass.
struct CpuPhaseWork {
  ClothConfig g;
  ClothState s;
  const ColourPass* passes;
  StepPhases phases;
  const float* air_speed;
  Vec3* triangle_force;

  int64_t Items(int p) const {
    Phase phase = phases.At(p);
    switch (phase.kind) {
      case Phase::kNone:
        return 0;
      case Phase::kAerodynamics:
        return g.ny - 1;
      case Phase::kPredict:
        return int64_t(g.nx) * g.ny;
      case Phase::kSolve:
        return PassItems(passes[phase.pass]);
      case Phase::kRings:
        return 1;
      case Phase::kFinish:
        return g.ny;
    }
    return 0;
  }
  void operator()(int p, int64_t i) const {
    Phase phase = phases.At(p);
    switch (phase.kind) {
      case Phase::kNone:
        break;
      case Phase::kAerodynamics:
        LaneCellForcesRow(g, s.x, s.v, air_speed, triangle_force, int(i));
        break;
      case Phase::kPredict:
        PredictIndex(g, s, i, (phase.extra & kGather) != 0);
        break;
      case Phase::kSolve: {
        const ColourPass& pass = passes[phase.pass];
        SolveRowItem(g, s, pass, phase.extra, int(i), RunsPerRow(pass), LaneFreeRuns{});
        break;
      }
      case Phase::kRings:
        SlideRingsAlongTheRod(g, s.x);
        break;
      case Phase::kFinish:
        LaneFinishRow(g, s, int(i));
        break;
    }
  }
};

// Smooth vertex normals: the area-weighted sum of the adjacent triangles' normals, per vertex.
template <class B>
void VertexNormals(const ClothConfig g, const Vec3* x, Vec3* normal) {
  ParallelFor<B>("cloth.normals", int64_t(g.nx) * g.ny, [=] SHEER_CPU_GPU(int64_t i) {
    int tris[6];
    int c, r;
    g.Particle(i, &c, &r);
    int n = AdjacentTriangles(g, c, r, tris);
    Vec3 sum(0.0f);
    for (int j = 0; j < n; ++j) sum += TriangleCross(g, x, tris[j]);
    float l = Length(sum);
    normal[i] = l > 0 ? sum / l : Vec3(0, 0, 1);
  });
}

template <class B>
void WriteCurtain(const ClothConfig g, const Vec3* x, const Vec3* normal, TriangleBuffers<B>* out, size_t offset,
                  uint32_t material) {
  Vec3 *p0 = Data(out->p0) + offset, *p1 = Data(out->p1) + offset, *p2 = Data(out->p2) + offset;
  Vec3 *n0 = Data(out->n0) + offset, *n1 = Data(out->n1) + offset, *n2 = Data(out->n2) + offset;
  uint32_t* m = Data(out->material) + offset;
  ParallelFor<B>("cloth.triangles", 2 * int64_t(g.nx - 1) * (g.ny - 1), [=] SHEER_CPU_GPU(int64_t t) {
    int a, b, c;
    TriangleVertices(g, int(t), &a, &b, &c);
    p0[t] = x[a];
    p1[t] = x[b];
    p2[t] = x[c];
    n0[t] = normal[a];
    n1[t] = normal[b];
    n2[t] = normal[c];
    m[t] = material;
  });
}

}  // namespace cloth

template <class B>
void ClothSimulation<B>::Init(const Scene& scene) {
  const CurtainDesc& d = scene.curtain;
  const WindDesc& w = scene.wind;
  FileLoc loc{scene.source.empty() ? std::string("scene") : scene.source, 0};
  auto check = [&](bool ok, const std::string& what) {
    if (!ok) throw Error(loc, what);
  };
  auto str = [](double v) { return std::to_string(v); };
  check(d.columns >= 2 && d.columns <= 2048, "curtain columns must be in [2, 2048], got " + std::to_string(d.columns));
  check(d.rows >= 2 && d.rows <= 2048, "curtain rows must be in [2, 2048], got " + std::to_string(d.rows));
  check(std::isfinite(d.width) && d.width > 0, "curtain width must be positive metres, got " + str(d.width));
  check(std::isfinite(d.height) && d.height > 0, "curtain height must be positive metres, got " + str(d.height));
  check(IsFinite(d.rod_start), "curtain rod_start must be finite");
  check(std::isfinite(d.mass) && d.mass > 0, "curtain mass must be positive kg/m^2, got " + str(d.mass));
  check(std::isfinite(d.stretch_compliance) && d.stretch_compliance >= 0,
        "curtain stretch_compliance must be 0 or more, got " + str(d.stretch_compliance));
  check(std::isfinite(d.bend_compliance) && d.bend_compliance >= 0,
        "curtain bend_compliance must be 0 or more, got " + str(d.bend_compliance));
  check(std::isfinite(d.damping) && d.damping >= 0 && d.damping <= 100,
        "curtain damping must be in [0, 100] per second, got " + str(d.damping));
  check(d.substeps >= 1 && d.substeps <= 200,
        "curtain substeps must be in [1, 200], got " + std::to_string(d.substeps));
  check(std::isfinite(d.wall_gap) && d.wall_gap >= 0,
        "curtain wall_gap must be 0 or more metres, got " + str(d.wall_gap));
  check(std::isfinite(d.drag_coefficient) && d.drag_coefficient >= 0 && d.drag_coefficient <= 10,
        "curtain drag_coefficient must be in [0, 10], got " + str(d.drag_coefficient));
  check(std::isfinite(d.lift_coefficient) && d.lift_coefficient >= 0 && d.lift_coefficient <= 10,
        "curtain lift_coefficient must be in [0, 10], got " + str(d.lift_coefficient));
  check(std::isfinite(w.speed) && w.speed >= 0 && w.speed <= 100,
        "wind speed must be in [0, 100] m/s, got " + str(w.speed));
  check(IsFinite(w.direction) && (w.speed == 0 || Length(w.direction) > 0),
        "wind direction must be a finite, non-zero vector");
  check(std::isfinite(w.gust_strength) && w.gust_strength >= 0 && w.gust_strength <= 10,
        "wind gust_strength must be in [0, 10], got " + str(w.gust_strength));
  check(std::isfinite(w.gust_period) && w.gust_period > 0,
        "wind gust_period must be positive seconds, got " + str(w.gust_period));
  for (size_t k = 0; k < scene.colliders.size(); ++k) {
    const Collider& c = scene.colliders[k];
    std::string name = "collider " + std::to_string(k);
    if (c.type == Collider::kSphere)
      check(IsFinite(c.center) && std::isfinite(c.radius) && c.radius > 0,
            name + ": a sphere needs a finite centre and a positive radius");
    else
      check(IsFinite(c.lo) && IsFinite(c.hi) && c.lo.x <= c.hi.x && c.lo.y <= c.hi.y && c.lo.z <= c.hi.z,
            name + ": a box needs finite min <= max");
  }

  ClothConfig& g = config_;
  g = ClothConfig();
  g.nx = d.columns;
  g.ny = d.rows;
  g.by_nx = Divider::Of(uint32_t(g.nx));
  g.by_cells = Divider::Of(uint32_t(g.nx - 1));
  g.substeps = d.substeps;
  g.dx = d.width / (d.columns - 1);
  g.dy = d.height / (d.rows - 1);
  g.rod_start = d.rod_start;
  g.rod_length = d.width;
  g.particle_mass = d.mass * d.width * d.height / (float(d.columns) * d.rows);
  g.inverse_mass = 1 / g.particle_mass;
  g.stretch_compliance = d.stretch_compliance;
  g.bend_compliance = d.bend_compliance;
  g.damping = d.damping;
  g.sliding_rings = d.sliding_rings;
  g.tethers = d.tethers;
  g.wall_z = d.rod_start.z - d.wall_gap;
  g.wind_direction = Length(w.direction) > 0 ? Normalize(w.direction) : Vec3(0, 0, 1);
  g.wind_speed = w.speed;
  g.gust_strength = w.gust_strength;
  g.gust_period = w.gust_period;
  g.drag = d.drag_coefficient;
  g.lift = d.lift_coefficient;
  g.collider_count = uint32_t(scene.colliders.size());

  // Hang flat from the rod; length that would reach below the floor lies on it, into the room
  std::vector<Vec3> rest(size_t(g.nx) * g.ny);
  float drop = g.rod_start.y - kClothMargin;
  for (int r = 0; r < g.ny; ++r)
    for (int c = 0; c < g.nx; ++c) {
      Vec3 p = g.RestPosition(c, r);
      float down = r * g.dy;
      if (down > drop && drop > 0) p = Vec3(p.x, kClothMargin, g.rod_start.z + (down - drop));
      rest[g.Index(c, r)] = p;
    }
  x_ = rest;
  x_prev_ = rest;
  v_.assign(rest.size(), Vec3(0.0f));
  triangle_force_.assign(TriangleCount(), Vec3(0.0f));
  particle_force_.assign(rest.size(), Vec3(0.0f));
  air_speed_.assign(g.nx - 1, 0.0f);
  vertex_normal_.assign(rest.size(), Vec3(0, 0, 1));
  std::vector<Collider> grown(scene.colliders.size());
  for (size_t k = 0; k < grown.size(); ++k) grown[k] = cloth::Grown(scene.colliders[k]);
  // Copied only when not empty: Thrust dereferences the null begin of an empty std::vector (UBSan)
  colliders_.resize(grown.size());
  if (!grown.empty()) thrust::copy(grown.begin(), grown.end(), colliders_.begin());
  pending_ = 0;
  steps_ = 0;
}

template <class B>
void ClothSimulation<B>::Step(float dt) {
  if (!(dt >= 0) || !std::isfinite(dt)) throw Error("cloth step must be 0 or more seconds, got " + std::to_string(dt));
  pending_ += dt;
  while (pending_ >= kClothStep * (1 - 1e-4)) {
    pending_ -= kClothStep;
    Advance();
  }
}

template <class B>
void ClothSimulation<B>::SetWindSpeed(float speed) {
  if (!(speed >= 0 && speed <= 100)) throw Error("wind speed must be in [0, 100] m/s, got " + std::to_string(speed));
  config_.wind_speed = speed;
}

template <class B>
void ClothSimulation<B>::Advance() {
  const ClothConfig g = config_;
  float h = float(kClothStep / g.substeps);
  cloth::EdgeColour colours[cloth::kMaxColours];
  int colour_count = cloth::EdgeColours(g, g.stretch_compliance / (h * h), g.bend_compliance / (h * h), colours);
  // Fused passes on the CPU, one colour per pass in small runs on a GPU (ColourPasses)
  bool fuse = fused_passes_;
  cloth::ColourPass passes[cloth::kMaxColours];
  int pass_count = cloth::ColourPasses(colours, colour_count, fuse, passes);
  // Predicting in the first pass needs it to take whole rows, every row
  const cloth::ColourPass& first = passes[0];
  if (fuse && (first.colour[0].r0 != 0 || first.colour[0].r_step != 1 || first.colour[0].nr != g.ny ||
               first.run < first.colour[0].nc))
    throw Error("cloth: the first fused constraint pass does not cover every row");
  cloth::ClothState s;
  s.x = Data(x_);
  s.x_prev = Data(x_prev_);
  s.v = Data(v_);
  s.force = Data(particle_force_);
  s.triangle_force = Data(triangle_force_);
  s.colliders = colliders_.empty() ? nullptr : Data(colliders_);
  s.h = h;
  s.inv_h = 1 / h;
  s.keep = cloth::Larger(0.0f, 1 - g.damping * h);
  float* air_speed = Data(air_speed_);
  cloth::Gusts<B>(g, air_speed, float(Time()));
  cloth::StepPhases phases = cloth::StepPhases::Of(g, pass_count, fuse);
  if constexpr (B::kKind == BackendKind::kCpu) {
    cloth::CpuPhaseWork work{g, s, passes, phases, air_speed, Data(triangle_force_)};
    CpuPhases(
        phases.Count(), [&](int p) { return work.Items(p); }, work);
  } else {
    for (int p = 0; p < phases.Count(); ++p)
      cloth::RunPhase<B>(g, s, passes, air_speed, Data(triangle_force_), phases.At(p));
  }
  ++steps_;
}

template <class B>
void ClothSimulation<B>::WriteTriangles(TriangleBuffers<B>* tris, size_t offset, uint32_t material) const {
  if (tris->size() < offset + TriangleCount())
    throw Error("cloth: triangle buffers hold " + std::to_string(tris->size()) + " triangles, the curtain needs " +
                std::to_string(offset + TriangleCount()));
  cloth::VertexNormals<B>(config_, Data(x_), Data(vertex_normal_));
  cloth::WriteCurtain<B>(config_, Data(x_), Data(vertex_normal_), tris, offset, material);
}

template <class B>
std::vector<Vec3> ClothSimulation<B>::Positions() const {
  std::vector<Vec3> out(x_.size());
  thrust::copy(x_.begin(), x_.end(), out.begin());
  return out;
}

}  // namespace sheer
