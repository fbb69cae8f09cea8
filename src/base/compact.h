// Scan-based stream compaction, the queue primitive of the tracer and the kd-tree builder.
#pragma once

#include <thrust/count.h>
#include <thrust/scan.h>

#include <algorithm>
#include <vector>

#include "base/parallel.h"

namespace sheer {

// Writes the indices i with flags[i] != 0 to out, in increasing order, and returns their count.
// `offsets` is scratch of n + 1 entries: the exclusive scan of the flags. Scan then scatter: no
// atomics, deterministic. On the CPU the scan goes in blocks: each block's sum, their prefix, then
// each block's scan and scatter from its prefix (the same offsets as one scan: integer sums).
template <class B>
uint32_t CompactIndices(const uint32_t* flags, uint32_t n, uint32_t* offsets, uint32_t* out) {
  if (n == 0) return 0;
  if constexpr (B::kKind == BackendKind::kCpu) {
    constexpr int64_t kBlock = 8192;
    const int64_t blocks = (int64_t(n) + kBlock - 1) / kBlock;
    std::vector<uint32_t> block_start(size_t(blocks) + 1, 0u);
    uint32_t* start = block_start.data();
    ParallelFor<B>("compact.block_sums", blocks, [=](int64_t b) {
      uint32_t sum = 0;
      for (int64_t i = b * kBlock, end = std::min<int64_t>(n, i + kBlock); i < end; ++i) sum += flags[i];
      start[b + 1] = sum;
    });
    for (int64_t b = 0; b < blocks; ++b) start[b + 1] += start[b];
    ParallelFor<B>("compact.scatter", blocks, [=](int64_t b) {
      uint32_t offset = start[b];
      for (int64_t i = b * kBlock, end = std::min<int64_t>(n, i + kBlock); i < end; ++i) {
        offsets[i] = offset;
        if (flags[i]) out[offset] = uint32_t(i);
        offset += flags[i];
      }
    });
    offsets[n] = start[blocks];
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
    constexpr int64_t kBlock = 8192;
    const int64_t blocks = (n + kBlock - 1) / kBlock;
    std::vector<uint32_t> block_count(size_t(blocks), 0u);
    uint32_t* count = block_count.data();
    ParallelFor<B>("count_if.blocks", blocks, [=](int64_t b) {
      uint32_t c = 0;
      for (int64_t i = b * kBlock, end = std::min(n, i + kBlock); i < end; ++i) c += pred(i) ? 1u : 0u;
      count[b] = c;
    });
    uint32_t total = 0;
    for (uint32_t c : block_count) total += c;
    return total;
  } else {
    return uint32_t(thrust::count_if(B::Policy(), thrust::counting_iterator<int64_t>(0),
                                     thrust::counting_iterator<int64_t>(n), pred));
  }
}

}  // namespace sheer
