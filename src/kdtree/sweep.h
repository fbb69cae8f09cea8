// One axis of the small-node stage's sweep (zhou_impl.h) where none of the node's triangles is
// clipped: the candidate planes k in [begin, end) of the axis in increasing order, each scored by
// Eq. (6) with the node's triangles below and above it, until the cost's lower bound reaches the
// best so far (no later plane can win then). A plane none of the node's triangles owns is scored
// but no candidate. SweepPlanes (zhou_impl.h) is the sweep for every backend; the CPU's
// SweepPlanesCpu takes eight planes at a time where the CPU has AVX-512 with its popcount
// (sweep_avx512.cpp), with the same float operations per plane: the same best plane, bit for bit.
#pragma once

#include <cstdint>

namespace sheer {
namespace zhou {

struct SweepAxis {
  const float* pos;                                // the planes' positions, sorted
  const uint64_t *below, *above, *owner;           // per plane: triangles below, above, owning it
  uint64_t plain;                                  // the node's triangles
  float lo, hi, face, perimeter, inv_area, bound;  // the cell along the axis; bound: the lower bound's scale
};

// The best plane so far: its cost (Eq. 6), index and counts below and above; k = -1 for none.
struct SweepBest {
  float cost;
  int k, below, above;
};

// The CPU's sweep, and whether it takes the planes in lanes on this CPU.
void SweepPlanesCpu(const SweepAxis& a, int begin, int end, SweepBest* best);
bool SweepPlanesInLanes();

// The eight-lane sweep (AVX-512 F, DQ, VL and VPOPCNTDQ): only where SweepPlanesInLanes().
void SweepPlanesAvx512(const SweepAxis& a, int begin, int end, SweepBest* best);

}  // namespace zhou
}  // namespace sheer
