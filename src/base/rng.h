// PCG32 random numbers (O'Neill 2014): deterministic streams for sampling and tests.
#pragma once

#include "base/common.h"

namespace sheer {

struct Rng {
  uint64_t state = 0x853c49e6748fea9bULL;
  uint64_t inc = 0xda3e39cb94b95bdbULL;

  SHEER_CPU_GPU Rng() {}
  SHEER_CPU_GPU explicit Rng(uint64_t seed, uint64_t stream = 1) {
    state = 0;
    inc = (stream << 1u) | 1u;
    NextU32();
    state += seed;
    NextU32();
  }
  SHEER_CPU_GPU uint32_t NextU32() {
    uint64_t old = state;
    state = old * 6364136223846793005ULL + inc;
    uint32_t xorshifted = uint32_t(((old >> 18u) ^ old) >> 27u);
    uint32_t rot = uint32_t(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((~rot + 1u) & 31));
  }
  // Uniform in [0, 1).
  SHEER_CPU_GPU float Uniform() {
    float u = float(NextU32() >> 8) * (1.0f / 16777216.0f);
    return u;
  }
};

}  // namespace sheer
