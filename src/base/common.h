// Sheer: definitions every unit shares.
#pragma once

#include <cstdint>

// Marks a function that both the CPU (g++) and the CUDA (nvcc) backends compile.
#if defined(__CUDACC__)
#define SHEER_CPU_GPU __host__ __device__
#else
#define SHEER_CPU_GPU
#endif

// Asks the compiler to inline a small function of a hot loop (a ray-triangle test).
#if defined(__CUDACC__)
#define SHEER_INLINE __forceinline__
#else
#define SHEER_INLINE inline __attribute__((always_inline))
#endif

// Compiles the functions that follow, up to SHEER_TARGET_END(), for an instruction set beyond the
// baseline (SHEER_TARGET_BEGIN("avx512f")); the units that use it call those functions only where
// the CPU has it, and include every shared header before it, so no inline function they share
// with other units needs more than the baseline. GCC 12 takes the undefined first operand inside
// some AVX-512 intrinsics for an uninitialized variable: that warning is off in between.
#define SHEER_PRAGMA(...) _Pragma(#__VA_ARGS__)
#if defined(__clang__)
#define SHEER_TARGET_BEGIN(isa) SHEER_PRAGMA(clang attribute push(__attribute__((target(isa))), apply_to = function))
#define SHEER_TARGET_END() SHEER_PRAGMA(clang attribute pop)
#else
#define SHEER_TARGET_BEGIN(isa)     \
  SHEER_PRAGMA(GCC push_options)    \
  SHEER_PRAGMA(GCC target(isa))     \
  SHEER_PRAGMA(GCC diagnostic push) \
  SHEER_PRAGMA(GCC diagnostic ignored "-Wuninitialized") SHEER_PRAGMA(GCC diagnostic ignored "-Wmaybe-uninitialized")
#define SHEER_TARGET_END() SHEER_PRAGMA(GCC diagnostic pop) SHEER_PRAGMA(GCC pop_options)
#endif

namespace sheer {

constexpr float kPi = 3.14159265358979323846f;
constexpr float kInvPi = 0.31830988618379067154f;
constexpr float kInfinity = 3.402823466e+38f;

}  // namespace sheer
