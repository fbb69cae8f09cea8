// The animated curtain (DESIGN.md section 6): extended position-based dynamics (XPBD, Macklin et
// al. 2016) with small steps (Macklin et al. 2019: many substeps, one constraint pass each) on a
// rectangular particle grid hung from a rod. Stretch, shear and bending are distance constraints
// solved in graph-coloured passes, so every pass is one race-free ParallelFor and the motion is
// deterministic and the same for any thread count. docs/cloth.md lists the parameters.
#pragma once

#include <cstdint>
#include <vector>

#include "base/parallel.h"
#include "scene/buffers.h"
#include "scene/scene.h"

namespace sheer {

// The fixed simulation clock: Step(dt) advances in steps of this many seconds.
constexpr double kClothStep = 1.0 / 60.0;
// Collision thickness: particles stay this far outside the wall, floor and colliders (metres).
constexpr float kClothMargin = 0.01f;
// The aerodynamic forces are evaluated every this many substeps (the wind changes far more slowly
// than a substep, 1/1200 s at 20 substeps).
constexpr int kAerodynamicsInterval = 4;
// Density of air (kg/m^3).
constexpr float kAirDensity = 1.2f;

// Division by a fixed divisor d <= 2048 of indices below 2^29, as a multiply and a shift (exact:
// k d < 2^40), so the kernels split flat indices into (column, row) cheaply.
struct Divider {
  uint32_t d = 1;
  uint64_t magic = uint64_t(1) << 40;

  static Divider Of(uint32_t divisor) { return {divisor, ((uint64_t(1) << 40) + divisor - 1) / divisor}; }
  SHEER_CPU_GPU uint32_t Quotient(uint32_t k) const { return uint32_t((k * magic) >> 40); }
};

// Everything a cloth kernel reads about the grid, its material and the wind, by value.
struct ClothConfig {
  int nx = 0, ny = 0;       // particles along the rod (columns) and down the curtain (rows)
  Divider by_nx, by_cells;  // division by nx and by nx - 1 (cells per row)
  int substeps = 1;
  float dx = 0, dy = 0;  // rest spacing along the rod and down the curtain
  Vec3 rod_start;
  float rod_length = 0;
  float particle_mass = 0, inverse_mass = 0;
  float stretch_compliance = 0, bend_compliance = 0;
  float damping = 0;
  bool sliding_rings = false, tethers = true;
  float wall_z = 0;
  Vec3 gravity = Vec3(0, -9.81f, 0);
  Vec3 wind_direction = Vec3(0, 0, 1);  // unit length
  float wind_speed = 0, gust_strength = 0, gust_period = 1;
  float drag = 0, lift = 0;
  uint32_t collider_count = 0;

  SHEER_CPU_GPU int Index(int c, int r) const { return r * nx + c; }
  // Column and row of particle i.
  SHEER_CPU_GPU void Particle(int64_t i, int* c, int* r) const {
    *r = int(by_nx.Quotient(uint32_t(i)));
    *c = int(i) - *r * nx;
  }
  SHEER_CPU_GPU Vec3 RestPosition(int c, int r) const { return rod_start + Vec3(c * dx, -r * dy, 0); }
};

template <class B>
class ClothSimulation {
 public:
  // From scene.curtain, scene.wind and scene.colliders; throws sheer::Error on nonsense parameters.
  void Init(const Scene& scene);
  // Advances the fixed simulation clock by dt seconds (whole 1/60 s steps of `substeps` substeps;
  // a remainder waits for the next call), so the motion does not depend on the frame rate.
  void Step(float dt);
  // A new mean wind speed (m/s, [0, 100]) from the next step on; the motion so far is kept.
  void SetWindSpeed(float speed);
  // Constraints solved in fused passes (the CPU's schedule) or one colour per pass (a GPU's); the
  // positions are the same either way. The default is the backend's.
  void SetFusedPasses(bool fused) { fused_passes_ = fused; }
  // 2 x (columns - 1) x (rows - 1).
  uint32_t TriangleCount() const { return uint32_t(2 * (config_.nx - 1) * (config_.ny - 1)); }
  // Writes the curtain's world-space triangles, with smooth area-weighted vertex normals, into
  // tris at [offset, offset + TriangleCount()), all of material `material`.
  void WriteTriangles(TriangleBuffers<B>* tris, size_t offset, uint32_t material) const;
  // Host copy of the particle positions, row by row from the rod down.
  std::vector<Vec3> Positions() const;

  const ClothConfig& Config() const { return config_; }
  // Simulated time so far (whole steps), seconds.
  double Time() const { return steps_ * kClothStep; }
  uint64_t StepCount() const { return steps_; }

 private:
  template <class T>
  using Vector = typename B::template Vector<T>;
  void Advance();

  ClothConfig config_;
  Vector<Vec3> x_, x_prev_, v_;
  Vector<Vec3> triangle_force_;  // aerodynamic force per triangle, a third for each vertex
  Vector<Vec3> particle_force_;  // gravity plus the adjacent triangles' share, per particle
  Vector<float> air_speed_;      // wind speed per column of cells this step
  mutable Vector<Vec3> vertex_normal_;
  Vector<Collider> colliders_;  // grown by the collision margin
  double pending_ = 0;          // seconds asked for but not yet simulated
  uint64_t steps_ = 0;
  bool fused_passes_ = B::kKind == BackendKind::kCpu;
};

}  // namespace sheer
