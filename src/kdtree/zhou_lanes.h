// The Zhou build's inner loops that the CPU runs in AVX-512 lanes where it has them
// (zhou_avx512.cpp), each with the scalar loop's float operations in the same order (that unit is
// built without fused multiply-adds), so the results are the scalar loop's bit for bit:
//
// - The small-node stage's sweep (zhou_impl.h) of a node none of whose triangles is clipped: axis
//   after axis, the candidate planes k in [begin, end) of the axis in increasing order, each scored
//   by Eq. (6) with the node's triangles below and above it, until the cost's lower bound reaches
//   the best so far (no later plane can win then). A plane none of the node's triangles owns is
//   scored but no candidate. SweepAxes (zhou_impl.h) is the sweep for every backend; the CPU's
//   SweepAxesCpu scores sixteen planes at a time where the CPU has AVX-512 with its popcount, the
//   first sixteen of all three axes before it takes any.
// - The large-node stage's binning of a chunk of references (TallyBins): per axis, the first of
//   the node's planes each box is below of and the first it is not above of, counted per plane;
//   the CPU's TallyBinsCpu takes sixteen boxes at a time.
// - The large-node stage's classification of a chunk of references (ClassifySides): each box's
//   side of the node's plane; the CPU's ClassifySidesCpu takes sixteen boxes at a time.
// - The small-node stage's candidate planes along one axis (SortPlanes): the faces of a small root's
//   boxes sorted, equal ones merged; the CPU's SortPlanesCpu ranks sixteen faces at a time against
//   all of them.
#pragma once

#include <cstdint>

#include "base/common.h"
#include "base/math.h"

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

// Whether the loops below run in lanes on this CPU (AVX-512 F, DQ, VL and VPOPCNTDQ).
bool ZhouLoopsInLanes();

// A small node's axes for the sweep: per axis its planes [begin, end) and the floor of their costs
// (every triangle is on one side at least, and each side's area is at least twice the face across
// the axis): an axis whose floor is not below the best so far is not swept.
struct SweepNode {
  SweepAxis axis[3];
  int begin[3], end[3];
  float floor[3];
};

// The CPU's sweep of a node's axes, and the sixteen-lane one (only where ZhouLoopsInLanes()):
// *best and *axis become the best plane's and its axis where one beats *best, else they stay.
void SweepAxesCpu(const SweepNode& node, SweepBest* best, int* axis);
void SweepAxesAvx512(const SweepNode& node, SweepBest* best, int* axis);

// Binned SAH of a large node over the three axes: the triangles below and above each of
// kLargeBins - 1 planes evenly spaced over each axis of the tight box; the middle plane is the
// spatial median.
constexpr int kLargeBins = 32;
constexpr int kLargePlanes = kLargeBins - 1;
constexpr int kMedianPlane = kLargeBins / 2 - 1;

// The number of a large node's planes below x (or, with or_equal, at or below x), as the split
// classifies: the plane nearest x, found from x's offset f in bin widths above the tight box's low
// face, decides (its neighbours are half a bin away or more, far beyond the rounding of f), so a
// box ending on a plane, as a grid's do, counts on its side. `planes` holds the kLargePlanes
// planes between the sentinels -inf and +inf.
SHEER_CPU_GPU inline int PlanesBelow(const float* planes, float f, float x, bool or_equal) {
  float g = f + 0.5f;
  int n = !(g > 0) ? 0 : g < float(kLargeBins) ? int(g) : kLargeBins;
  // Branch free (whether x is above its nearest plane is a coin toss)
  float p = planes[n];
  return n - 1 + int(or_equal ? p <= x : p < x);
}

// A large node's planes per axis (between the sentinels), its tight box's low face and its bins
// per unit length (0 along a flat axis).
struct BinPlanes {
  float planes[3][kLargeBins + 1];
  float lo[3], scale[3];
};

// Per axis and plane q, how many boxes have q as the first plane they are below of
// (first_below) and as the first they are not above of (first_not_above).
struct BinTally {
  uint32_t first_below[3][kLargeBins], first_not_above[3][kLargeBins];
};

// Adds boxes [begin, end) to the tally t.
SHEER_CPU_GPU inline void TallyBins(const BinPlanes& p, const Aabb* boxes, uint32_t begin, uint32_t end, BinTally* t) {
  for (uint32_t k = begin; k < end; ++k) {
    Aabb b = boxes[k];
    for (int a = 0; a < 3; ++a) {
      float lo = b.lo[a], hi = b.hi[a];
      ++t->first_below[a][PlanesBelow(p.planes[a], (lo - p.lo[a]) * p.scale[a], lo, lo != hi)];
      ++t->first_not_above[a][PlanesBelow(p.planes[a], (hi - p.lo[a]) * p.scale[a], hi, false)];
    }
  }
}

// Which side of a candidate plane a (clipped) triangle box belongs to. A box lying flat in the
// plane goes below, so it is never lost.
SHEER_CPU_GPU inline bool GoesBelow(const Aabb& b, int axis, float split) {
  return b.lo[axis] < split || (b.lo[axis] == split && b.hi[axis] == split);
}
SHEER_CPU_GPU inline bool GoesAbove(const Aabb& b, int axis, float split) { return b.hi[axis] > split; }

// Where the classification sends a reference: below the plane, above it, and whether it was clipped
// (then its boxes on each side are its own, else it keeps its box).
constexpr uint8_t kSideBelow = 1, kSideAbove = 2, kSideClipped = 4;

// A chunk's references below and above a plane (not counting those on both sides), and those on
// both sides.
struct SideCounts {
  uint32_t below, above, straddling;
};

// The sides of boxes [begin, end) of the plane x[axis] = split: side[k] = kSideBelow | kSideAbove
// as GoesBelow and GoesAbove say. The boxes on both sides (the caller clips them) are also listed
// in straddling[0, straddling), in order.
SHEER_CPU_GPU inline SideCounts ClassifySides(const Aabb* boxes, uint32_t begin, uint32_t end, int axis, float split,
                                              uint8_t* side, uint32_t* straddling) {
  SideCounts n = {0, 0, 0};
  for (uint32_t k = begin; k < end; ++k) {
    bool below = GoesBelow(boxes[k], axis, split), above = GoesAbove(boxes[k], axis, split);
    side[k] = uint8_t((below ? kSideBelow : 0) | (above ? kSideAbove : 0));
    if (below && above) {
      straddling[n.straddling++] = k;
    } else {
      n.below += below;
      n.above += above;
    }
  }
  return n;
}

// The CPU's classification, and the sixteen-lane one (only where ZhouLoopsInLanes()).
SideCounts ClassifySidesCpu(const Aabb* boxes, uint32_t begin, uint32_t end, int axis, float split, uint8_t* side,
                            uint32_t* straddling);
SideCounts ClassifySidesAvx512(const Aabb* boxes, uint32_t begin, uint32_t end, int axis, float split, uint8_t* side,
                               uint32_t* straddling);

// The CPU's tally, and the sixteen-lane one (only where ZhouLoopsInLanes()).
void TallyBinsCpu(const BinPlanes& p, const Aabb* boxes, uint32_t begin, uint32_t end, BinTally* t);
void TallyBinsAvx512(const BinPlanes& p, const Aabb* boxes, uint32_t begin, uint32_t end, BinTally* t);

// The faces of boxes [0, n) along `axis` (n <= 64), sorted with equal faces merged, into
// pos[0, m): per plane the boxes whose low face (starts) and whose high face (ends) lie there;
// returns m. Merged faces keep the first one's value (-0 or +0) in the order box 0's low face, its
// high face, box 1's low face, ...
SHEER_CPU_GPU inline int SortPlanes(const Aabb* boxes, int n, int axis, float* pos, uint64_t* starts, uint64_t* ends) {
  int m = 0, near[2] = {0, 0};
  for (int j = 0; j < n; ++j)
    for (int e = 0; e < 2; ++e) {
      float x = e ? boxes[j].hi[axis] : boxes[j].lo[axis];
      // The first plane above x, walking from the previous box's (neighbours share planes)
      int k = near[e] < m ? near[e] : m;
      while (k > 0 && pos[k - 1] > x) --k;
      while (k < m && !(pos[k] > x)) ++k;
      if (k == 0 || pos[k - 1] != x) {
        for (int q = m; q > k; --q) {
          pos[q] = pos[q - 1];
          starts[q] = starts[q - 1];
          ends[q] = ends[q - 1];
        }
        pos[k] = x;
        starts[k] = ends[k] = 0;
        ++m;
      } else {
        --k;
      }
      near[e] = k;
      (e ? ends[k] : starts[k]) |= uint64_t(1) << j;
    }
  return m;
}

// The CPU's sort, and the sixteen-lane one (only where ZhouLoopsInLanes()).
int SortPlanesCpu(const Aabb* boxes, int n, int axis, float* pos, uint64_t* starts, uint64_t* ends);
int SortPlanesAvx512(const Aabb* boxes, int n, int axis, float* pos, uint64_t* starts, uint64_t* ends);

}  // namespace zhou
}  // namespace sheer
