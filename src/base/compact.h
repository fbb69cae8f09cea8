// Scan-based stream compaction, the queue primitive of the tracer and the kd-tree builder.
#pragma once

#include <thrust/scan.h>

#include "base/parallel.h"

namespace sheer {

// Writes the indices i with flags[i] != 0 to out, in increasing order, and returns their count.
// `offsets` is scratch of n + 1 entries. Exclusive scan then scatter: no atomics, deterministic.
template <class B>
uint32_t CompactIndices(const uint32_t* flags, uint32_t n, uint32_t* offsets, uint32_t* out) {
  if (n == 0) return 0;
  thrust::exclusive_scan(B::Policy(), flags, flags + n, offsets);
  ParallelFor<B>("compact.scatter", n, [=] SHEER_CPU_GPU(int64_t i) {
    if (flags[i]) out[offsets[i]] = uint32_t(i);
    if (i == int64_t(n) - 1) offsets[n] = offsets[i] + (flags[i] ? 1u : 0u);
  });
  return B::Read(offsets + n);
}

}  // namespace sheer
