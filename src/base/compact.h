// Scan-based stream compaction, the queue primitive of the tracer and the kd-tree builder.
#pragma once

#include <thrust/count.h>
#include <thrust/scan.h>

#include <algorithm>

#include "base/parallel.h"

namespace sheer {

// The CPU's block-wise passes below: [0, n) in at most kCpuBlocks blocks of at least 8192 items
// (enough for a team of a few threads, and a fixed array of per-block values: no allocation).
constexpr int64_t kCpuBlocks = 64;
struct CpuBlocks {
  int64_t n, size, count;
  explicit CpuBlocks(int64_t n_)
      : n(n_), size(std::max<int64_t>(8192, (n_ + kCpuBlocks - 1) / kCpuBlocks)), count((n_ + size - 1) / size) {}
  int64_t Begin(int64_t b) const { return b * size; }
  int64_t End(int64_t b) const { return std::min(n, (b + 1) * size); }
};

// Writes the indices i with flags[i] != 0 to out, in increasing order, and returns their count.
// `offsets` is scratch of n + 1 entries: the exclusive scan of the flags. Scan then scatter: no
// atomics, deterministic. On the CPU the scan goes in blocks: each block's sum, their prefix, then
// each block's scan and scatter from its prefix (the same offsets as one scan: integer sums).
template <class B>
uint32_t CompactIndices(const uint32_t* flags, uint32_t n, uint32_t* offsets, uint32_t* out) {
  if (n == 0) return 0;
  if constexpr (B::kKind == BackendKind::kCpu) {
    const CpuBlocks blocks(n);
    uint32_t start[kCpuBlocks + 1] = {};
    ParallelFor<B>("compact.block_sums", blocks.count, [&](int64_t b) {
      uint32_t sum = 0;
      for (int64_t i = blocks.Begin(b); i < blocks.End(b); ++i) sum += flags[i];
      start[b + 1] = sum;
    });
    for (int64_t b = 0; b < blocks.count; ++b) start[b + 1] += start[b];
    ParallelFor<B>("compact.scatter", blocks.count, [&](int64_t b) {
      uint32_t offset = start[b];
      for (int64_t i = blocks.Begin(b); i < blocks.End(b); ++i) {
        offsets[i] = offset;
        if (flags[i]) out[offset] = uint32_t(i);
        offset += flags[i];
      }
    });
    offsets[n] = start[blocks.count];
    return offsets[n];
  } else {
    thrust::exclusive_scan(B::Policy(), flags, flags + n, offsets);
    ParallelFor<B>("compact.scatter", n, [=] SHEER_CPU_GPU(int64_t i) {
      if (flags[i]) out[offsets[i]] = uint32_t(i);
      if (i == int64_t(n) - 1) offsets[n] = offsets[i] + (flags[i] ? 1u : 0u);
    });
    return B::Read(offsets + n);
  }
}

// The number of i in [0, n) with pred(i); on the CPU in blocks, one count per block.
template <class B, class P>
uint32_t CountIf(int64_t n, P pred) {
  if (n <= 0) return 0;
  if constexpr (B::kKind == BackendKind::kCpu) {
    const CpuBlocks blocks(n);
    uint32_t count[kCpuBlocks] = {};
    ParallelFor<B>("count_if.blocks", blocks.count, [&](int64_t b) {
      for (int64_t i = blocks.Begin(b); i < blocks.End(b); ++i) count[b] += pred(i) ? 1u : 0u;
    });
    uint32_t total = 0;
    for (int64_t b = 0; b < blocks.count; ++b) total += count[b];
    return total;
  } else {
    return uint32_t(thrust::count_if(B::Policy(), thrust::counting_iterator<int64_t>(0),
                                     thrust::counting_iterator<int64_t>(n), pred));
  }
}

}  // namespace sheer
