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

namespace sheer {

constexpr float kPi = 3.14159265358979323846f;
constexpr float kInvPi = 0.31830988618379067154f;
constexpr float kInfinity = 3.402823466e+38f;

}  // namespace sheer
