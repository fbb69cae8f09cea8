// ZhouBuilder<B>: the Zhou et al. 2008 kd-tree build as a sequence of data-parallel steps, written
// once for every backend. Included by zhou.cpp (CpuBackend) and kdtree.cu (CudaBackend).
#pragma once

#include <thrust/copy.h>
#include <thrust/reduce.h>
#include <thrust/scan.h>

#include <chrono>
#include <vector>

#include "base/error.h"
#include "kdtree/clip.h"
#include "kdtree/kdtree.h"
#include "kdtree/zhou_lanes.h"

namespace sheer {

namespace zhou {

// Guards of the large-node stage: a node at this depth, or after this many splits that did not
// reduce its larger child, is handed on (to the small stage, or as a leaf when over T).
constexpr uint32_t kMaxLargeDepth = 40;
constexpr uint32_t kMaxBadSplits = 3;
// Runaway duplication guard: once a level holds more references than this many per triangle,
// its nodes become leaves (each level at most doubles the references, so memory stays bounded).
constexpr uint32_t kMaxReferencesPerTriangle = 4;
// Per small root, the subtree may use at most this many nodes and leaf references per triangle.
constexpr uint32_t kSmallNodeBudget = 8;
constexpr uint32_t kSmallRefBudget = 8;
// Build-node kinds: 0..2 interior split axis, 3 handed to the small stage.
constexpr uint32_t kSmallRootKind = 3;
constexpr uint32_t kNoParent = 0xffffffffu;

SHEER_CPU_GPU inline int Popcount(uint64_t x) {
#if defined(__CUDA_ARCH__)
  return __popcll(x);
#elif defined(__POPCNT__)
  return __builtin_popcountll(x);
#else
  // SWAR count where the target has no popcnt instruction
  x = x - ((x >> 1) & 0x5555555555555555ull);
  x = (x & 0x3333333333333333ull) + ((x >> 2) & 0x3333333333333333ull);
  x = (x + (x >> 4)) & 0x0f0f0f0f0f0f0f0full;
  return int((x * 0x0101010101010101ull) >> 56);
#endif
}

SHEER_CPU_GPU inline int LowestBit(uint64_t x) {
#if defined(__CUDA_ARCH__)
  return __ffsll((long long)x) - 1;
#else
  return __builtin_ctzll(x);
#endif
}

// Union of two boxes with plain comparisons (they inline; the boxes hold no NaN).
struct AabbUnion {
  SHEER_CPU_GPU Aabb operator()(const Aabb& a, const Aabb& b) const {
    Aabb r;
    for (int k = 0; k < 3; ++k) {
      r.lo[k] = a.lo[k] < b.lo[k] ? a.lo[k] : b.lo[k];
      r.hi[k] = a.hi[k] > b.hi[k] ? a.hi[k] : b.hi[k];
    }
    return r;
  }
};

// Per child of a level: how many large nodes, small roots, references of each, and chunks (of
// kBinChunk references) of the large ones it adds.
struct ChildCounts {
  uint32_t large = 0, small = 0, large_refs = 0, small_refs = 0, large_chunks = 0;
};
struct ChildCountsPlus {
  SHEER_CPU_GPU ChildCounts operator()(const ChildCounts& a, const ChildCounts& b) const {
    ChildCounts c;
    c.large = a.large + b.large;
    c.small = a.small + b.small;
    c.large_refs = a.large_refs + b.large_refs;
    c.small_refs = a.small_refs + b.small_refs;
    c.large_chunks = a.large_chunks + b.large_chunks;
    return c;
  }
};

// The bad splits of a node's children: a split (not an empty-space cut) whose larger child has all
// the parent's references is bad.
SHEER_CPU_GPU inline uint32_t ChildBadSplits(uint32_t parent_bad, uint32_t cut, uint32_t parent, uint32_t below,
                                             uint32_t above) {
  uint32_t larger = below > above ? below : above;
  return parent_bad + (cut == 0 && larger >= parent ? 1u : 0u);
}

// Child cell of a split node (side 0: below the plane). Each coordinate picked rather than one
// written by index: a cell written a float at a time is read back in wider pieces, and each such
// load waits for the stores to retire.
SHEER_CPU_GPU inline Aabb ChildCell(const Aabb& cell, int axis, float split, int side) {
  auto pick = [&](float v, int a, int s) { return a == axis && s == side ? split : v; };
  return {{pick(cell.lo.x, 0, 1), pick(cell.lo.y, 1, 1), pick(cell.lo.z, 2, 1)},
          {pick(cell.hi.x, 0, 0), pick(cell.hi.y, 1, 0), pick(cell.hi.z, 2, 0)}};
}

// A large node's split before the SAH: an empty-space cut where one side of the cell is more than
// Ce empty along an axis (the emptiest side wins), else none (cut 0) and the longest axis of the
// tight box.
struct LargeSplit {
  int axis = 0;
  float split = 0;
  uint32_t cut = 0;  // 1: the part below the plane is empty, 2: the part above
};
SHEER_CPU_GPU inline LargeSplit EmptySpaceCut(const Aabb& tight, const Aabb& cell) {
  LargeSplit r;
  Vec3 extent = cell.Extent();
  float best_gap = kEmptySpaceRatio;
  for (int a = 0; a < 3; ++a) {
    if (!(extent[a] > 0)) continue;
    float below = (tight.lo[a] - cell.lo[a]) / extent[a];
    float above = (cell.hi[a] - tight.hi[a]) / extent[a];
    if (below > best_gap) {
      best_gap = below;
      r = {a, tight.lo[a], 1};
    }
    if (above > best_gap) {
      best_gap = above;
      r = {a, tight.hi[a], 2};
    }
  }
  if (r.cut == 0) r.axis = MaxAxis(tight.Extent());
  return r;
}

SHEER_CPU_GPU inline float BinPlane(const Aabb& tight, int axis, int q) {
  if (q == kMedianPlane) return 0.5f * (tight.lo[axis] + tight.hi[axis]);
  return tight.lo[axis] + (tight.hi[axis] - tight.lo[axis]) * (float(q + 1) / float(kLargeBins));
}

// A large node's planes over its tight box, as the binning tallies against them.
SHEER_CPU_GPU inline BinPlanes MakeBinPlanes(const Aabb& tight) {
  BinPlanes p;
  for (int a = 0; a < 3; ++a) {
    p.planes[a][0] = -kInfinity;
    for (int q = 0; q < kLargePlanes; ++q) p.planes[a][q + 1] = BinPlane(tight, a, q);
    p.planes[a][kLargeBins] = kInfinity;
    p.lo[a] = tight.lo[a];
    p.scale[a] = tight.hi[a] > tight.lo[a] ? float(kLargeBins) / (tight.hi[a] - tight.lo[a]) : 0.0f;
  }
  return p;
}

struct BinCounts {
  uint32_t below[3][kLargePlanes], above[3][kLargePlanes];

  SHEER_CPU_GPU void Add(const BinCounts& o) {
    for (int a = 0; a < 3; ++a)
      for (int q = 0; q < kLargePlanes; ++q) {
        below[a][q] += o.below[a][q];
        above[a][q] += o.above[a][q];
      }
  }
};

SHEER_CPU_GPU inline void SweepAxes(const SweepNode& node, SweepBest* best, int* axis);

// The large stage's tally and classification and the small stage's sort and sweep as each backend
// runs them (zhou_lanes.h): on the CPU in lanes where it can.
template <class B>
struct BuildLoops {
  SHEER_CPU_GPU static void Tally(const BinPlanes& p, const Aabb* boxes, uint32_t begin, uint32_t end, BinTally* t) {
    TallyBins(p, boxes, begin, end, t);
  }
  SHEER_CPU_GPU static void Sweep(const SweepNode& node, SweepBest* best, int* axis) { SweepAxes(node, best, axis); }
  SHEER_CPU_GPU static int Sort(const Aabb* boxes, int n, int axis, float* pos, uint64_t* starts, uint64_t* ends) {
    return SortPlanes(boxes, n, axis, pos, starts, ends);
  }
  SHEER_CPU_GPU static SideCounts Classify(const Aabb* boxes, uint32_t begin, uint32_t end, int axis, float split,
                                           uint8_t* side, uint32_t* straddling) {
    return ClassifySides(boxes, begin, end, axis, split, side, straddling);
  }
};
template <>
struct BuildLoops<CpuBackend> {
  static void Tally(const BinPlanes& p, const Aabb* boxes, uint32_t begin, uint32_t end, BinTally* t) {
    TallyBinsCpu(p, boxes, begin, end, t);
  }
  static void Sweep(const SweepNode& node, SweepBest* best, int* axis) { SweepAxesCpu(node, best, axis); }
  static int Sort(const Aabb* boxes, int n, int axis, float* pos, uint64_t* starts, uint64_t* ends) {
    return SortPlanesCpu(boxes, n, axis, pos, starts, ends);
  }
  static SideCounts Classify(const Aabb* boxes, uint32_t begin, uint32_t end, int axis, float split, uint8_t* side,
                             uint32_t* straddling) {
    return ClassifySidesCpu(boxes, begin, end, axis, split, side, straddling);
  }
};

// Relative slack of the small stage's lower bounds of the SAH cost (well above float rounding).
constexpr float kBoundSlack = 1e-5f;

// The per-node steps of a level run on one thread below this many items (waking the team costs
// more): the SAH of a node (summing its chunks' counts, 93 planes), and the bookkeeping per node or
// child (the large stage's, and the output's sizes and addresses).
constexpr int64_t kSahTeamFrom = 16, kCheapTeamFrom = 4096;

// A node's references are taken in chunks of this many, the parallel items of the large stage's
// passes over references; a node sums its chunks' results in a loop.
constexpr uint32_t kBinChunk = 512;
// The references [*begin, *end) of chunk c, which belongs to node i.
SHEER_CPU_GPU inline void ChunkRange(const uint32_t* act_first, const uint32_t* chunk_first, uint32_t i, uint32_t c,
                                     uint32_t* begin, uint32_t* end) {
  *begin = act_first[i] + (c - chunk_first[i]) * kBinChunk;
  *end = *begin + kBinChunk < act_first[i + 1] ? *begin + kBinChunk : act_first[i + 1];
}

// Masks of the triangles (by their small-root boxes) below and above the plane s of one axis, from
// its sorted candidates: at a candidate its own masks; between two, the lower one's started and
// above masks (nothing starts or ends in the gap).
struct PlaneMasks {
  uint64_t below, above;
};
// k: the first candidate at or above s.
SHEER_CPU_GPU inline PlaneMasks MasksAtIndex(const float* pos, const uint64_t* below, const uint64_t* above,
                                             const uint64_t* started, int m, uint64_t all, float s, int k) {
  if (k < m && pos[k] == s) return {below[k], above[k]};
  if (k == 0) return {0, all};
  return {started[k - 1], above[k - 1]};
}

// The first of the sorted values v[k..end) above x (or at least x), by bisection.
SHEER_CPU_GPU inline int FirstAbove(const float* v, int k, int end, float x, bool or_equal) {
  while (k < end) {
    int mid = (k + end) >> 1;
    if (v[mid] > x || (or_equal && v[mid] == x))
      end = mid;
    else
      k = mid + 1;
  }
  return k;
}

SHEER_CPU_GPU inline void InsertSorted(float* v, int n, float x) {
  int k = n;
  for (; k > 0 && v[k - 1] > x; --k) v[k] = v[k - 1];
  v[k] = x;
}

// The boxes of a small node's clipped triangles along one axis, sorted, to count them on either
// side of a plane by the classification rule (below: lo < s or flat at s; above: hi > s).
struct ClippedPlanes {
  float lo[kLargeNodeSize], hi[kLargeNodeSize], flat[kLargeNodeSize];
  int n = 0, flat_n = 0;

  SHEER_CPU_GPU void Gather(const Aabb* boxes, uint64_t mask, int axis) {
    n = flat_n = 0;
    for (; mask; mask &= mask - 1) {
      const Aabb& b = boxes[LowestBit(mask)];
      InsertSorted(lo, n, b.lo[axis]);
      InsertSorted(hi, n, b.hi[axis]);
      ++n;
      if (b.lo[axis] == b.hi[axis]) InsertSorted(flat, flat_n++, b.lo[axis]);
    }
  }
};

// ClippedPlanes' counts below and above planes visited in increasing order, by cursors that only
// move forward.
struct ClippedCursor {
  int lo_below = 0, flat_below = 0, flat_at_most = 0, hi_at_most = 0;

  SHEER_CPU_GPU void Advance(const ClippedPlanes& p, float s) {
    while (lo_below < p.n && p.lo[lo_below] < s) ++lo_below;
    while (flat_below < p.flat_n && p.flat[flat_below] < s) ++flat_below;
    while (flat_at_most < p.flat_n && p.flat[flat_at_most] <= s) ++flat_at_most;
    while (hi_at_most < p.n && p.hi[hi_at_most] <= s) ++hi_at_most;
  }
  SHEER_CPU_GPU int Below() const { return lo_below + flat_at_most - flat_below; }
  SHEER_CPU_GPU int Above(const ClippedPlanes& p) const { return p.n - hi_at_most; }
};

}  // namespace zhou

template <class B>
struct ZhouBuffers {
  template <class T>
  using Vector = typename B::template Vector<T>;
  // Triangle references of the active level (double-buffered by level parity)
  Vector<uint32_t> ref_tri[2];
  Vector<Aabb> ref_box[2];
  Vector<Aabb> box_below, box_above;
  Vector<uint8_t> ref_side;
  Vector<uint32_t> chunk_below, chunk_above;
  // Active large nodes of the level (tight: the union of the node's reference boxes, within its cell)
  Vector<uint32_t> act_id[2], act_first[2], act_depth[2], act_bad[2];
  Vector<Aabb> act_cell[2], act_tight[2];
  Vector<uint32_t> act_axis, act_cut;
  Vector<float> act_split;
  // Chunks of the level's references: each node's first chunk, each chunk's node (by level parity),
  // per chunk its bin counts and the union of its boxes on each side of the split
  Vector<uint32_t> act_chunk_first[2], chunk_node[2];
  Vector<zhou::BinCounts> chunk_bins;
  Vector<Aabb> chunk_box_below, chunk_box_above;
  Vector<zhou::ChildCounts> child_counts, child_scan;
  Vector<Aabb> child_cell;
  // Build nodes of the large stage (children allocated in pairs)
  Vector<uint32_t> bn_kind, bn_child;
  Vector<float> bn_split;
  Vector<uint32_t> bn_size, bn_refs, bn_addr, bn_ref_offset;
  // Small roots and their references
  Vector<Aabb> sr_cell;
  Vector<uint32_t> sr_first, sr_count, sr_depth, sr_node;
  Vector<uint32_t> sref_tri;
  Vector<Aabb> sref_box;
  Vector<uint32_t> sr_node_budget, sr_ref_budget, sr_nodes_used, sr_refs_used;
  Vector<KdNode> sub_nodes;
  Vector<uint32_t> sub_refs;
  // Host copies for the statistics
  thrust::host_vector<KdNode> host_nodes;
  std::vector<uint32_t> level_begin;
};

namespace zhou {

using Clock = std::chrono::steady_clock;
inline double Milliseconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// The large stage's work arrays only grow: their counts are the level's, not their sizes, so a
// level or a build that needs fewer elements than the last one fills none (a resize that grows a
// vector value-initializes the new elements, on one thread).
template <class V>
void GrowTo(V& v, size_t n) {
  if (v.size() < n) v.resize(n);
}

// Init: a box per triangle; the root cell bounds them all.
template <class B>
Aabb InitStage(const TriangleView& tris, ZhouBuffers<B>& z) {
  uint32_t n = tris.count;
  GrowTo(z.ref_tri[0], n);
  GrowTo(z.ref_box[0], n);
  uint32_t* ref_tri = Data(z.ref_tri[0]);
  Aabb* ref_box = Data(z.ref_box[0]);
  ParallelFor<B>("kdtree.init", n, [=] SHEER_CPU_GPU(int64_t i) {
    ref_tri[i] = uint32_t(i);
    ref_box[i] = tris.Bounds(uint32_t(i));
  });
  return thrust::reduce(B::Policy(), ref_box, ref_box + n, Aabb(), AabbUnion());
}

// One breadth-first level of the large-node stage: its nodes' references are cut into `chunks`
// chunks of kBinChunk (a large node has more than T, so at least one chunk each), the parallel items
// of the passes over references. Returns the number of large nodes of the next level.
template <class B>
uint32_t LargeNodeLevel(const TriangleView& tris, ZhouBuffers<B>& z, int cur, uint32_t nodes, uint32_t chunks,
                        uint32_t refs, uint32_t child_base, uint32_t* next_refs, uint32_t* next_chunks) {
  int nxt = cur ^ 1;
  const uint32_t* ref_tri = Data(z.ref_tri[cur]);
  const Aabb* ref_box = Data(z.ref_box[cur]);
  const uint32_t* act_id = Data(z.act_id[cur]);
  const uint32_t* act_first = Data(z.act_first[cur]);
  const uint32_t* act_depth = Data(z.act_depth[cur]);
  const uint32_t* act_bad = Data(z.act_bad[cur]);
  const Aabb* act_cell = Data(z.act_cell[cur]);
  const Aabb* act_tight = Data(z.act_tight[cur]);
  const uint32_t* chunk_first = Data(z.act_chunk_first[cur]);
  const uint32_t* chunk_node = Data(z.chunk_node[cur]);
  GrowTo(z.chunk_bins, chunks);
  BinCounts* chunk_bins = Data(z.chunk_bins);
  GrowTo(z.act_axis, nodes);
  GrowTo(z.act_cut, nodes);
  GrowTo(z.act_split, nodes);
  uint32_t* act_axis = Data(z.act_axis);
  uint32_t* act_cut = Data(z.act_cut);
  float* act_split = Data(z.act_split);
  uint32_t* bn_kind = Data(z.bn_kind);
  uint32_t* bn_child = Data(z.bn_child);
  float* bn_split = Data(z.bn_split);

  // Nodes without an empty-space cut: the binned SAH plane over the three axes (ties: the
  // longest axis, the median). This pass, the classification and the scatter take the chunks in
  // even shares, the same share of each to a thread, so a thread finds the references it reads in
  // its own cache, where the pass before it (or the last level's scatter, in the same order) left
  // them
  ParallelForEven<B>("kdtree.large.bins", chunks, [=] SHEER_CPU_GPU(int64_t c) {
    uint32_t i = chunk_node[c];
    Aabb tight = act_tight[i];
    if (EmptySpaceCut(tight, act_cell[i]).cut != 0) return;
    // Per reference and axis, the first plane it is below of and the first it is not above of,
    // then prefix sums over those counts
    BinPlanes planes = MakeBinPlanes(tight);
    uint32_t begin, end;
    ChunkRange(act_first, chunk_first, i, uint32_t(c), &begin, &end);
    BinTally tally = {};
    BuildLoops<B>::Tally(planes, ref_box, begin, end, &tally);
    BinCounts& counts = chunk_bins[c];
    for (int a = 0; a < 3; ++a) {
      uint32_t below = 0, above = end - begin;
      for (int q = 0; q < kLargePlanes; ++q) {
        below += tally.first_below[a][q];
        above -= tally.first_not_above[a][q];
        counts.below[a][q] = below;
        counts.above[a][q] = above;
      }
    }
  });
  // Split each node: the empty-space cut, else the binned SAH
  auto sah = [=] SHEER_CPU_GPU(int64_t i) {
    Aabb cell = act_cell[i], tight = act_tight[i];
    LargeSplit cut = EmptySpaceCut(tight, cell);
    int axis = cut.axis;
    float split = cut.split;
    if (cut.cut == 0) {
      Vec3 ext = cell.Extent();
      BinCounts c = chunk_bins[chunk_first[i]];
      for (uint32_t k = chunk_first[i] + 1; k < chunk_first[i + 1]; ++k) c.Add(chunk_bins[k]);
      int longest = axis;
      float best = 0;
      for (int x = 0; x < 3; ++x) {
        int a = (longest + x) % 3;
        if (x > 0 && !(tight.hi[a] > tight.lo[a])) continue;
        int u = a == 2 ? 0 : a + 1, v = 3 - a - u;
        float face = ext[u] * ext[v], perimeter = ext[u] + ext[v];
        for (int k = 0; k < kLargePlanes; ++k) {
          int q = (kMedianPlane + k) % kLargePlanes;
          float s = BinPlane(tight, a, q);
          float cost = float(c.below[a][q]) * (face + perimeter * (s - cell.lo[a])) +
                       float(c.above[a][q]) * (face + perimeter * (cell.hi[a] - s));
          if ((x == 0 && k == 0) || cost < best) {
            best = cost;
            axis = a;
            split = s;
          }
        }
      }
    }
    act_axis[i] = uint32_t(axis);
    act_cut[i] = cut.cut;
    act_split[i] = split;
    uint32_t id = act_id[i];
    bn_kind[id] = uint32_t(axis);
    bn_child[id] = child_base + 2 * uint32_t(i);
    bn_split[id] = split;
  };
  ParallelFor<B>("kdtree.large.sah", nodes, sah, kSahTeamFrom);

  // Classify references, a chunk at a time: each reference's sides (kSide*); straddling triangles
  // are clipped to each child cell (only they get boxes of their own on each side)
  GrowTo(z.ref_side, refs);
  GrowTo(z.box_below, refs);
  GrowTo(z.box_above, refs);
  GrowTo(z.chunk_below, chunks);
  GrowTo(z.chunk_above, chunks);
  uint8_t* ref_side = Data(z.ref_side);
  Aabb* box_below = Data(z.box_below);
  Aabb* box_above = Data(z.box_above);
  uint32_t* chunk_below = Data(z.chunk_below);
  uint32_t* chunk_above = Data(z.chunk_above);
  ParallelForEven<B>("kdtree.large.classify", chunks, [=] SHEER_CPU_GPU(int64_t c) {
    uint32_t i = chunk_node[c];
    int axis = int(act_axis[i]);
    float split = act_split[i];
    uint32_t cut = act_cut[i];
    uint32_t begin, end;
    ChunkRange(act_first, chunk_first, i, uint32_t(c), &begin, &end);
    uint32_t n_below = 0, n_above = 0;
    if (cut != 0) {  // an empty-space cut: every reference on the one side
      for (uint32_t k = begin; k < end; ++k) ref_side[k] = cut == 2 ? kSideBelow : kSideAbove;
      (cut == 2 ? n_below : n_above) = end - begin;
    } else {
      uint32_t straddling[kBinChunk];
      SideCounts n = BuildLoops<B>::Classify(ref_box, begin, end, axis, split, ref_side, straddling);
      n_below = n.below;
      n_above = n.above;
      for (uint32_t q = 0; q < n.straddling; ++q) {
        uint32_t k = straddling[q], t = ref_tri[k];
        SplitClippedTriangle(tris.p0[t], tris.p1[t], tris.p2[t], ref_box[k], axis, split, box_below + k, box_above + k);
        bool below = !box_below[k].Empty(), above = !box_above[k].Empty();
        ref_side[k] = uint8_t(kSideClipped | (below ? kSideBelow : 0) | (above ? kSideAbove : 0));
        n_below += below;
        n_above += above;
      }
    }
    chunk_below[c] = n_below;
    chunk_above[c] = n_above;
  });

  // Children: large ones stay in the stage, the rest become small roots. Per node, its chunks'
  // counts become their offsets among the node's references on each side (an exclusive prefix sum
  // in place)
  uint32_t children = 2 * nodes;
  GrowTo(z.child_counts, children + 1);
  GrowTo(z.child_scan, children + 1);
  GrowTo(z.child_cell, children);
  ChildCounts* child_counts = Data(z.child_counts);
  Aabb* child_cell = Data(z.child_cell);
  auto children_of = [=] SHEER_CPU_GPU(int64_t node) {
    uint32_t i = uint32_t(node);
    if (i == nodes) {
      child_counts[children] = ChildCounts();
      return;
    }
    uint32_t below = 0, above = 0;
    for (uint32_t c = chunk_first[i]; c < chunk_first[i + 1]; ++c) {
      uint32_t b = chunk_below[c], a = chunk_above[c];
      chunk_below[c] = below;
      chunk_above[c] = above;
      below += b;
      above += a;
    }
    uint32_t depth = act_depth[i] + 1;
    uint32_t bad = ChildBadSplits(act_bad[i], act_cut[i], act_first[i + 1] - act_first[i], below, above);
    for (int side = 0; side < 2; ++side) {
      uint32_t count = side == 0 ? below : above;
      bool large = count > kLargeNodeSize && depth < kMaxLargeDepth && bad < kMaxBadSplits;
      ChildCounts cc;
      cc.large = large;
      cc.small = !large;
      cc.large_refs = large ? count : 0;
      cc.small_refs = large ? 0 : count;
      cc.large_chunks = large ? (count + kBinChunk - 1) / kBinChunk : 0;
      child_counts[2 * i + side] = cc;
      child_cell[2 * i + side] = ChildCell(act_cell[i], int(act_axis[i]), act_split[i], side);
    }
  };
  ParallelFor<B>("kdtree.large.children", nodes + 1, children_of, kCheapTeamFrom);
  thrust::exclusive_scan(B::Policy(), child_counts, child_counts + children + 1, Data(z.child_scan), ChildCounts(),
                         ChildCountsPlus());
  ChildCounts total = B::Read(Data(z.child_scan) + children);

  // Grow the next level's arrays, the small roots, and the build nodes
  uint32_t sr_base = uint32_t(z.sr_cell.size());
  uint32_t sref_base = uint32_t(z.sref_tri.size());
  GrowTo(z.act_id[nxt], total.large);
  GrowTo(z.act_first[nxt], total.large + 1);
  GrowTo(z.act_depth[nxt], total.large);
  GrowTo(z.act_bad[nxt], total.large);
  GrowTo(z.act_cell[nxt], total.large);
  GrowTo(z.act_tight[nxt], total.large);
  GrowTo(z.act_chunk_first[nxt], total.large + 1);
  GrowTo(z.chunk_node[nxt], total.large_chunks);
  GrowTo(z.ref_tri[nxt], total.large_refs);
  GrowTo(z.ref_box[nxt], total.large_refs);
  for (auto* v : {&z.sr_first, &z.sr_count, &z.sr_depth, &z.sr_node}) v->resize(sr_base + total.small);
  z.sr_cell.resize(sr_base + total.small);
  z.sref_tri.resize(sref_base + total.small_refs);
  z.sref_box.resize(sref_base + total.small_refs);
  z.bn_kind.resize(child_base + children);
  z.bn_child.resize(child_base + children);
  z.bn_split.resize(child_base + children);
  bn_kind = Data(z.bn_kind);
  bn_child = Data(z.bn_child);

  const ChildCounts* child_scan = Data(z.child_scan);
  uint32_t* n_id = Data(z.act_id[nxt]);
  uint32_t* n_first = Data(z.act_first[nxt]);
  uint32_t* n_depth = Data(z.act_depth[nxt]);
  uint32_t* n_bad = Data(z.act_bad[nxt]);
  Aabb* n_cell = Data(z.act_cell[nxt]);
  Aabb* n_tight = Data(z.act_tight[nxt]);
  uint32_t* n_chunk_first = Data(z.act_chunk_first[nxt]);
  uint32_t* n_chunk_node = Data(z.chunk_node[nxt]);
  Aabb* sr_cell = Data(z.sr_cell);
  uint32_t* sr_first = Data(z.sr_first);
  uint32_t* sr_count = Data(z.sr_count);
  uint32_t* sr_depth = Data(z.sr_depth);
  uint32_t* sr_node = Data(z.sr_node);
  uint32_t total_large_refs = total.large_refs, total_large_chunks = total.large_chunks;

  // Scatter the references to their children, a chunk at a time in order (the order of the parent's),
  // with the union of the chunk's boxes on each side
  GrowTo(z.chunk_box_below, chunks);
  GrowTo(z.chunk_box_above, chunks);
  Aabb* chunk_box_below = Data(z.chunk_box_below);
  Aabb* chunk_box_above = Data(z.chunk_box_above);
  uint32_t* n_ref_tri = Data(z.ref_tri[nxt]);
  Aabb* n_ref_box = Data(z.ref_box[nxt]);
  uint32_t* sref_tri = Data(z.sref_tri);
  Aabb* sref_box = Data(z.sref_box);
  ParallelForEven<B>("kdtree.large.scatter", chunks, [=] SHEER_CPU_GPU(int64_t c) {
    uint32_t i = chunk_node[c];
    uint32_t begin, end;
    ChunkRange(act_first, chunk_first, i, uint32_t(c), &begin, &end);
    // Per side, where the chunk's references go
    uint32_t* tri_out[2];
    Aabb* box_out[2];
    for (int side = 0; side < 2; ++side) {
      uint32_t child = 2 * i + uint32_t(side);
      uint32_t offset = side == 0 ? chunk_below[c] : chunk_above[c];
      bool large = child_counts[child].large;
      uint32_t dst = large ? child_scan[child].large_refs + offset : sref_base + child_scan[child].small_refs + offset;
      tri_out[side] = (large ? n_ref_tri : sref_tri) + dst;
      box_out[side] = (large ? n_ref_box : sref_box) + dst;
    }
    Aabb* box_begin[2] = {box_out[0], box_out[1]};
    for (uint32_t k = begin; k < end; ++k) {
      uint8_t side = ref_side[k];
      uint32_t t = ref_tri[k];
      if (side & kSideBelow) {
        *tri_out[0]++ = t;
        *box_out[0]++ = side & kSideClipped ? box_below[k] : ref_box[k];
      }
      if (side & kSideAbove) {
        *tri_out[1]++ = t;
        *box_out[1]++ = side & kSideClipped ? box_above[k] : ref_box[k];
      }
    }
    // The union of the boxes on each side
    for (int side = 0; side < 2; ++side) {
      Aabb box_union;
      for (const Aabb* b = box_begin[side]; b < box_out[side]; ++b) box_union = AabbUnion()(box_union, *b);
      (side == 0 ? chunk_box_below : chunk_box_above)[c] = box_union;
    }
  });

  // The children: the large ones become the next level's nodes (with their chunks), the others small roots
  auto emit = [=] SHEER_CPU_GPU(int64_t c) {
    uint32_t i = uint32_t(c) >> 1;
    uint32_t id = child_base + uint32_t(c);
    ChildCounts cc = child_counts[c], at = child_scan[c];
    const ChildCounts& below = child_counts[2 * i];
    const ChildCounts& above = child_counts[2 * i + 1];
    uint32_t bad = ChildBadSplits(act_bad[i], act_cut[i], act_first[i + 1] - act_first[i],
                                  below.large_refs + below.small_refs, above.large_refs + above.small_refs);
    if (cc.large) {
      n_id[at.large] = id;
      n_first[at.large] = at.large_refs;
      n_depth[at.large] = act_depth[i] + 1;
      n_bad[at.large] = bad;
      n_cell[at.large] = child_cell[c];
      // Its tight box: the union of its references' boxes (the parent's chunks' on its side)
      const Aabb* chunk_box = c & 1 ? chunk_box_above : chunk_box_below;
      Aabb tight;
      for (uint32_t k = chunk_first[i]; k < chunk_first[i + 1]; ++k) tight = AabbUnion()(tight, chunk_box[k]);
      n_tight[at.large] = Intersection(tight, child_cell[c]);
      n_chunk_first[at.large] = at.large_chunks;
      for (uint32_t k = 0; k < cc.large_chunks; ++k) n_chunk_node[at.large_chunks + k] = at.large;
    } else {
      uint32_t r = sr_base + at.small;
      bn_kind[id] = kSmallRootKind;
      bn_child[id] = r;
      sr_cell[r] = child_cell[c];
      sr_first[r] = sref_base + at.small_refs;
      sr_count[r] = cc.small_refs;
      sr_depth[r] = act_depth[i] + 1;
      sr_node[r] = id;
    }
    if (c == children - 1) {
      n_first[at.large + cc.large] = total_large_refs;
      n_chunk_first[at.large + cc.large] = total_large_chunks;
    }
  };
  ParallelFor<B>("kdtree.large.emit", children, emit, kCheapTeamFrom);
  *next_refs = total.large_refs;
  *next_chunks = total.large_chunks;
  return total.large;
}

// Ends the large-node stage early: every active node of the level becomes a leaf.
template <class B>
void HandOffLevel(ZhouBuffers<B>& z, int cur, uint32_t nodes, uint32_t refs) {
  uint32_t sr_base = uint32_t(z.sr_cell.size());
  uint32_t sref_base = uint32_t(z.sref_tri.size());
  for (auto* v : {&z.sr_first, &z.sr_count, &z.sr_depth, &z.sr_node}) v->resize(sr_base + nodes);
  z.sr_cell.resize(sr_base + nodes);
  z.sref_tri.resize(sref_base + refs);
  z.sref_box.resize(sref_base + refs);
  thrust::copy(B::Policy(), Data(z.ref_tri[cur]), Data(z.ref_tri[cur]) + refs, Data(z.sref_tri) + sref_base);
  thrust::copy(B::Policy(), Data(z.ref_box[cur]), Data(z.ref_box[cur]) + refs, Data(z.sref_box) + sref_base);
  const uint32_t* act_id = Data(z.act_id[cur]);
  const uint32_t* act_first = Data(z.act_first[cur]);
  const uint32_t* act_depth = Data(z.act_depth[cur]);
  const Aabb* act_cell = Data(z.act_cell[cur]);
  uint32_t* bn_kind = Data(z.bn_kind);
  uint32_t* bn_child = Data(z.bn_child);
  Aabb* sr_cell = Data(z.sr_cell);
  uint32_t* sr_first = Data(z.sr_first);
  uint32_t* sr_count = Data(z.sr_count);
  uint32_t* sr_depth = Data(z.sr_depth);
  uint32_t* sr_node = Data(z.sr_node);
  ParallelFor<B>("kdtree.large.handoff", nodes, [=] SHEER_CPU_GPU(int64_t i) {
    uint32_t r = sr_base + uint32_t(i), id = act_id[i];
    bn_kind[id] = kSmallRootKind;
    bn_child[id] = r;
    sr_cell[r] = act_cell[i];
    sr_first[r] = sref_base + act_first[i];
    sr_count[r] = act_first[i + 1] - act_first[i];
    sr_depth[r] = act_depth[i];
    sr_node[r] = id;
  });
}

// The sweep along one axis (zhou_lanes.h), one plane at a time.
SHEER_CPU_GPU inline void SweepPlanes(const SweepAxis& a, int begin, int end, SweepBest* best) {
  for (int k = begin; k < end; ++k) {
    bool owned = (a.owner[k] & a.plain) != 0;
    float s = a.pos[k];
    int nb = Popcount(a.below[k] & a.plain), na = Popcount(a.above[k] & a.plain);
    // Further planes have no fewer triangles below and no less area below
    float area_below = 2 * (a.face + a.perimeter * (s - a.lo));
    if (kTraversalCost + float(nb) * area_below * a.bound >= best->cost) return;
    float area_above = 2 * (a.face + a.perimeter * (a.hi - s));
    float cost = kTraversalCost + kIntersectCost * (float(nb) * area_below + float(na) * area_above) * a.inv_area;
    if (cost < best->cost && owned) *best = {cost, k, nb, na};
  }
}

// The sweeps of a node's axes one after another from the best so far.
SHEER_CPU_GPU inline void SweepAxes(const SweepNode& node, SweepBest* best, int* axis) {
  for (int a = 0; a < 3; ++a) {
    if (node.floor[a] >= best->cost) continue;
    SweepBest found{best->cost, -1, 0, 0};
    SweepPlanes(node.axis[a], node.begin[a], node.end[a], &found);
    if (found.k >= 0) {
      *best = found;
      *axis = a;
    }
  }
}

// Small-node stage: per small root, the exact SAH (Eq. 6) over the 6 box planes of its triangles,
// with 64-bit triangle masks; each subtree is written in preorder into the root's slot.
template <class B>
void SmallNodeStage(const TriangleView& tris, bool perfect_splits, ZhouBuffers<B>& z) {
  uint32_t roots = uint32_t(z.sr_cell.size());
  z.sr_node_budget.resize(roots + 1);
  z.sr_ref_budget.resize(roots + 1);
  z.sr_nodes_used.resize(roots);
  z.sr_refs_used.resize(roots);
  const uint32_t* sr_count = Data(z.sr_count);
  uint32_t* node_budget = Data(z.sr_node_budget);
  uint32_t* ref_budget = Data(z.sr_ref_budget);
  ParallelFor<B>("kdtree.small.budget", roots + 1, [=] SHEER_CPU_GPU(int64_t r) {
    uint32_t n = r < roots ? sr_count[r] : 0;
    bool splits = n > 0 && n <= kLargeNodeSize;
    node_budget[r] = r < roots ? (splits ? kSmallNodeBudget * n + 1 : 1) : 0;
    ref_budget[r] = splits ? kSmallRefBudget * n : n;
  });
  thrust::exclusive_scan(B::Policy(), node_budget, node_budget + roots + 1, node_budget);
  thrust::exclusive_scan(B::Policy(), ref_budget, ref_budget + roots + 1, ref_budget);
  z.sub_nodes.resize(B::Read(node_budget + roots));
  z.sub_refs.resize(B::Read(ref_budget + roots));

  const Aabb* sr_cell = Data(z.sr_cell);
  const uint32_t* sr_first = Data(z.sr_first);
  const uint32_t* sr_depth = Data(z.sr_depth);
  const uint32_t* sref_tri = Data(z.sref_tri);
  const Aabb* sref_box = Data(z.sref_box);
  KdNode* sub_nodes = Data(z.sub_nodes);
  uint32_t* sub_refs = Data(z.sub_refs);
  uint32_t* nodes_used = Data(z.sr_nodes_used);
  uint32_t* refs_used = Data(z.sr_refs_used);
  ParallelFor<B>("kdtree.small.build", roots, [=] SHEER_CPU_GPU(int64_t r) {
    uint32_t n = sr_count[r], first = sr_first[r];
    KdNode* out_nodes = sub_nodes + node_budget[r];
    uint32_t* out_refs = sub_refs + ref_budget[r];
    uint32_t max_nodes = node_budget[r + 1] - node_budget[r];
    uint32_t max_refs = ref_budget[r + 1] - ref_budget[r];
    if (n == 0 || n > kLargeNodeSize) {
      out_nodes[0] = KdNode::Leaf(n, 0);
      for (uint32_t k = 0; k < n; ++k) out_refs[k] = sref_tri[first + k];
      nodes_used[r] = 1;
      refs_used[r] = n;
      return;
    }
    // Split candidates: the 6 box planes of each triangle, sorted per axis with equal planes merged
    // (owners: the triangles whose box starts or ends there), with masks of the triangles below and
    // above: below = lo < s or flat at s, above = hi > s, as prefix unions over the sorted planes
    constexpr int kAxisCandidates = 2 * kLargeNodeSize;
    static_assert(kAxisCandidates <= 255, "candidate ranges are kept in uint8_t");
    float cand_pos[3 * kAxisCandidates];
    uint64_t cand_owner[3 * kAxisCandidates], cand_below[3 * kAxisCandidates], cand_above[3 * kAxisCandidates];
    uint64_t cand_started[3 * kAxisCandidates];
    int cand_count[3];
    const Aabb* boxes = sref_box + first;
    uint64_t all = n == 64 ? ~uint64_t(0) : (uint64_t(1) << n) - 1;
    for (int axis = 0; axis < 3; ++axis) {
      float* pos = cand_pos + axis * kAxisCandidates;
      uint64_t* starts = cand_below + axis * kAxisCandidates;
      uint64_t* ends = cand_above + axis * kAxisCandidates;
      int m = BuildLoops<B>::Sort(boxes, int(n), axis, pos, starts, ends);
      cand_count[axis] = m;
      uint64_t started = 0, ended = 0;
      for (int k = 0; k < m; ++k) {
        uint64_t s_k = starts[k], e_k = ends[k];
        cand_owner[axis * kAxisCandidates + k] = s_k | e_k;
        starts[k] = started | (s_k & e_k);
        started |= s_k;
        ended |= e_k;
        ends[k] = all & ~ended;
        cand_started[axis * kAxisCandidates + k] = started;
      }
    }
    // Depth-first over the subtree, preorder; the right child's index is patched into its parent.
    // `clipped`: the triangles whose small-root box leaves the cell, with their exact boxes (the
    // part inside the cell, perfect splits) in `exact`: a left child finds them there (it follows its
    // parent), a right child in `pool` (a stack: the pending right children's boxes, newest on top),
    // or, where the pool was full, clips them again.
    constexpr uint32_t kBoxesInPlace = 0xffffffffu, kBoxesReclip = 0xfffffffeu;
    constexpr uint32_t kPoolSize = 2 * kLargeNodeSize;
    // range: per axis, the candidates strictly inside the cell, [range[a][0], range[a][1])
    struct Item {
      uint64_t set, clipped;
      Aabb cell;
      uint32_t depth, parent, boxes;
      uint8_t range[3][2];
    };
    Item stack[kMaxTreeDepth + 4];
    Aabb exact[kLargeNodeSize], exact_above[kLargeNodeSize], pool[kPoolSize];
    uint32_t pool_top = 0;
    ClippedPlanes planes;
    // The node in hand `it`: a split goes on to its left child and stacks the right one
    int sp = 0;
    Item it = {all, 0, sr_cell[r], sr_depth[r], kNoParent, kBoxesInPlace, {}};
    for (int axis = 0; axis < 3; ++axis) {
      const float* pos = cand_pos + axis * kAxisCandidates;
      it.range[axis][0] = uint8_t(FirstAbove(pos, 0, cand_count[axis], it.cell.lo[axis], false));
      it.range[axis][1] = uint8_t(FirstAbove(pos, 0, cand_count[axis], it.cell.hi[axis], true));
    }
    uint32_t used_nodes = 0, used_refs = 0, pending_refs = n;
    for (;;) {
      uint32_t me = used_nodes++;
      if (it.parent != kNoParent) out_nodes[it.parent].bits |= me << 2;
      if (it.boxes == kBoxesReclip) {
        for (uint64_t bits = it.clipped; bits; bits &= bits - 1) {
          int j = LowestBit(bits);
          uint32_t t = sref_tri[first + j];
          exact[j] = ClipTriangleToBox(tris.p0[t], tris.p1[t], tris.p2[t], Intersection(boxes[j], it.cell));
          if (exact[j].Empty()) {
            it.set &= ~(uint64_t(1) << j);
            --pending_refs;
          }
        }
        it.clipped &= it.set;
      } else if (it.boxes != kBoxesInPlace) {
        uint32_t k = it.boxes;
        for (uint64_t bits = it.clipped; bits; bits &= bits - 1) exact[LowestBit(bits)] = pool[k++];
        pool_top = it.boxes;
      }
      uint64_t plain = it.set & ~it.clipped;
      int count = Popcount(it.set);
      // Eq. (6): SAH(x) = C_ts + (|L & set| A_L + |R & set| A_R) / A, candidates strictly inside:
      // the planes of the triangles inside the cell, then those of the clipped triangles' boxes
      float best = kIntersectCost * float(count);
      int best_axis = -1;
      float best_s = 0;
      int best_below = 0, best_above = 0, best_k = 0;  // best_k: the first of the axis' planes at or above best_s
      float area = it.cell.SurfaceArea();
      if (count > 0 && area > 0 && it.depth < uint32_t(kMaxTreeDepth)) {
        Vec3 ext = it.cell.Extent();
        float inv_area = 1.0f / area;
        // Lower bounds of the cost, a little low so rounding never skips a plane that would win
        float bound_scale = kIntersectCost * inv_area * (1 - kBoundSlack);
        // Every triangle is on one side at least, and each side's area is at least 2 face
        auto floor_of = [&](float face) { return kTraversalCost + float(count) * 2 * face * bound_scale; };
        // No clipped triangle: the plain sweep of the three axes
        if (it.clipped == 0) {
          SweepNode node;
          for (int axis = 0; axis < 3; ++axis) {
            int u = axis == 2 ? 0 : axis + 1, v = 3 - axis - u, c = axis * kAxisCandidates;
            float face = ext[u] * ext[v], perimeter = ext[u] + ext[v];
            node.axis[axis] = {cand_pos + c, cand_below + c,   cand_above + c,   cand_owner + c,
                               plain,        it.cell.lo[axis], it.cell.hi[axis], face,
                               perimeter,    inv_area,         bound_scale};
            node.begin[axis] = it.range[axis][0];
            node.end[axis] = it.range[axis][1];
            node.floor[axis] = floor_of(face);
          }
          SweepBest found{best, -1, 0, 0};
          BuildLoops<B>::Sweep(node, &found, &best_axis);
          if (best_axis >= 0) {
            best = found.cost;
            best_s = cand_pos[best_axis * kAxisCandidates + found.k];
            best_below = found.below;
            best_above = found.above;
            best_k = found.k;
          }
        }
        // Else, with clipped triangles, axis by axis: their boxes' planes counted apart
        for (int axis = 0; axis < 3 && it.clipped != 0; ++axis) {
          int u = axis == 2 ? 0 : axis + 1, v = 3 - axis - u;
          float face = ext[u] * ext[v], perimeter = ext[u] + ext[v];
          float lo = it.cell.lo[axis], hi = it.cell.hi[axis];
          if (floor_of(face) >= best) continue;
          planes.Gather(exact, it.clipped, axis);
          auto area_below_of = [&](float s) { return 2 * (face + perimeter * (s - lo)); };
          auto score = [&](float s, int k, int nb, int na, float area_below, bool candidate) {
            float area_above = 2 * (face + perimeter * (hi - s));
            float cost = kTraversalCost + kIntersectCost * (float(nb) * area_below + float(na) * area_above) * inv_area;
            if (cost < best && candidate) {
              best = cost;
              best_axis = axis;
              best_s = s;
              best_below = nb;
              best_above = na;
              best_k = k;
            }
          };
          // The clipped triangles counted with cursors: both loops visit planes in increasing order
          ClippedCursor at;
          for (int k = it.range[axis][0]; k < it.range[axis][1]; ++k) {
            // A plane none of the cell's unclipped triangles owns is no candidate, but it is scored
            // anyway and only kept out of the minimum: which planes a cell owns is a coin toss, a
            // branch on it mispredicted, and the stop below holds at any plane (both its counts and
            // its area grow along the axis)
            int c = axis * kAxisCandidates + k;
            bool owned = (cand_owner[c] & plain) != 0;
            float s = cand_pos[c];
            int nb = Popcount(cand_below[c] & plain), na = Popcount(cand_above[c] & plain);
            at.Advance(planes, s);
            nb += at.Below();
            na += at.Above(planes);
            // Further planes have no fewer triangles below and no less area below
            float area_below = area_below_of(s);
            if (kTraversalCost + float(nb) * area_below * bound_scale >= best) break;
            score(s, k, nb, na, area_below, owned);
          }
          // The planes of the clipped boxes: their lower faces, then their upper faces
          const float* pos = cand_pos + axis * kAxisCandidates;
          int m = cand_count[axis], k = 0;
          for (int q = 0; q < 2 * planes.n; ++q) {
            if (q == 0 || q == planes.n) {
              at = ClippedCursor();
              k = 0;
            }
            const float* plane = q < planes.n ? planes.lo + q : planes.hi + (q - planes.n);
            float s = *plane;
            if (!(s > lo && s < hi) || (q != 0 && q != planes.n && s == plane[-1])) continue;
            while (k < m && pos[k] < s) ++k;
            PlaneMasks pm = MasksAtIndex(pos, cand_below + axis * kAxisCandidates, cand_above + axis * kAxisCandidates,
                                         cand_started + axis * kAxisCandidates, m, all, s, k);
            at.Advance(planes, s);
            score(s, k, Popcount(pm.below & plain) + at.Below(), Popcount(pm.above & plain) + at.Above(planes),
                  area_below_of(s), true);
          }
        }
      }
      // Keep within the root's slot: nodes emitted + pending + two children, references likewise
      if (best_axis >= 0 && (used_nodes + uint32_t(sp) + 2 > max_nodes ||
                             pending_refs - uint32_t(count) + uint32_t(best_below + best_above) > max_refs))
        best_axis = -1;
      if (best_axis < 0) {
        out_nodes[me] = KdNode::Leaf(uint32_t(count), used_refs);
        for (uint64_t bits = it.set; bits; bits &= bits - 1) out_refs[used_refs++] = sref_tri[first + LowestBit(bits)];
        if (sp == 0) break;
        it = stack[--sp];
        continue;
      }
      int axis = best_axis;
      float s = best_s;
      out_nodes[me] = KdNode::Interior(axis, s, 0);
      Aabb cell_below = ChildCell(it.cell, axis, s, 0), cell_above = ChildCell(it.cell, axis, s, 1);
      const float* pos = cand_pos + axis * kAxisCandidates;
      PlaneMasks pm = MasksAtIndex(pos, cand_below + axis * kAxisCandidates, cand_above + axis * kAxisCandidates,
                                   cand_started + axis * kAxisCandidates, cand_count[axis], all, s, best_k);
      uint64_t set_below = pm.below & plain, set_above = pm.above & plain;
      for (uint64_t bits = it.clipped; bits; bits &= bits - 1) {
        int j = LowestBit(bits);
        if (GoesBelow(exact[j], axis, s)) set_below |= uint64_t(1) << j;
        if (GoesAbove(exact[j], axis, s)) set_above |= uint64_t(1) << j;
      }
      // Perfect splits: a straddling triangle is clipped to its box and split at the plane, giving
      // its exact box on each side (a side it misses drops it)
      uint64_t straddle = perfect_splits ? set_below & set_above : 0, clipped = it.clipped | straddle;
      for (uint64_t bits = straddle; bits; bits &= bits - 1) {
        int j = LowestBit(bits);
        uint64_t bit = uint64_t(1) << j;
        uint32_t t = sref_tri[first + j];
        Aabb box = it.clipped & bit ? exact[j] : boxes[j];
        SplitClippedTriangle(tris.p0[t], tris.p1[t], tris.p2[t], box, axis, s, &exact[j], &exact_above[j]);
        if (exact[j].Empty()) set_below &= ~bit;
        if (exact_above[j].Empty()) set_above &= ~bit;
      }
      // The right child's boxes onto the pool, the left child's stay in place
      uint64_t clipped_above = clipped & set_above;
      bool to_pool = pool_top + uint32_t(Popcount(clipped_above)) <= kPoolSize;
      // Field by field: an aggregate is built in a temporary and copied in pieces other than its
      // stores' (each load then waits for the stores to retire)
      Item& above = stack[sp++];
      above.set = set_above;
      above.clipped = clipped_above;
      above.cell = cell_above;
      above.depth = it.depth + 1;
      above.parent = me;
      above.boxes = to_pool ? pool_top : kBoxesReclip;
      if (to_pool)
        for (uint64_t bits = clipped_above; bits; bits &= bits - 1) {
          int j = LowestBit(bits);
          pool[pool_top++] = straddle & (uint64_t(1) << j) ? exact_above[j] : exact[j];
        }
      pending_refs += uint32_t(Popcount(set_below) + Popcount(set_above)) - uint32_t(count);
      for (int a = 0; a < 3; ++a)
        for (int e = 0; e < 2; ++e) above.range[a][e] = it.range[a][e];
      // The split lies strictly inside the cell, so the planes below it in the cell end at best_k
      // and those above start past the split's own plane, where it is a candidate
      above.range[axis][0] = uint8_t(best_k + (best_k < cand_count[axis] && pos[best_k] == s ? 1 : 0));
      it.set = set_below;
      it.clipped = set_below & clipped;
      it.cell = cell_below;
      it.depth += 1;
      it.parent = kNoParent;
      it.boxes = kBoxesInPlace;
      it.range[axis][1] = uint8_t(best_k);
    }
    nodes_used[r] = used_nodes;
    refs_used[r] = used_refs;
  });
}

// Output: subtree sizes bottom-up, preorder addresses top-down, then the compact nodes.
template <class B>
void OutputStage(ZhouBuffers<B>& z, KdTree<B>* tree) {
  uint32_t build_nodes = uint32_t(z.bn_kind.size());
  z.bn_size.resize(build_nodes);
  z.bn_refs.resize(build_nodes);
  z.bn_addr.resize(build_nodes);
  z.bn_ref_offset.resize(build_nodes);
  const uint32_t* kind = Data(z.bn_kind);
  const uint32_t* child = Data(z.bn_child);
  const float* split = Data(z.bn_split);
  uint32_t* size = Data(z.bn_size);
  uint32_t* nrefs = Data(z.bn_refs);
  uint32_t* addr = Data(z.bn_addr);
  uint32_t* ref_offset = Data(z.bn_ref_offset);
  const uint32_t* nodes_used = Data(z.sr_nodes_used);
  const uint32_t* refs_used = Data(z.sr_refs_used);
  const std::vector<uint32_t>& level = z.level_begin;
  int levels = int(level.size()) - 1;
  for (int l = levels - 1; l >= 0; --l) {
    uint32_t begin = level[l];
    auto sizes = [=] SHEER_CPU_GPU(int64_t k) {
      uint32_t i = begin + uint32_t(k);
      if (kind[i] == kSmallRootKind) {
        size[i] = nodes_used[child[i]];
        nrefs[i] = refs_used[child[i]];
      } else {
        size[i] = 1 + size[child[i]] + size[child[i] + 1];
        nrefs[i] = nrefs[child[i]] + nrefs[child[i] + 1];
      }
    };
    ParallelFor<B>("kdtree.output.sizes", level[l + 1] - begin, sizes, kCheapTeamFrom);
  }
  ParallelFor<B>("kdtree.output.root", 1, [=] SHEER_CPU_GPU(int64_t) {
    addr[0] = 0;
    ref_offset[0] = 0;
  });
  for (int l = 0; l < levels; ++l) {
    uint32_t begin = level[l];
    auto addresses = [=] SHEER_CPU_GPU(int64_t k) {
      uint32_t i = begin + uint32_t(k);
      if (kind[i] == kSmallRootKind) return;
      uint32_t c = child[i];
      addr[c] = addr[i] + 1;
      addr[c + 1] = addr[i] + 1 + size[c];
      ref_offset[c] = ref_offset[i];
      ref_offset[c + 1] = ref_offset[i] + nrefs[c];
    };
    ParallelFor<B>("kdtree.output.addresses", level[l + 1] - begin, addresses, kCheapTeamFrom);
  }
  uint32_t total_nodes = B::Read(size), total_refs = B::Read(nrefs);
  tree->nodes.resize(total_nodes);
  tree->indices.resize(total_refs);
  KdNode* out = Data(tree->nodes);
  uint32_t* indices = Data(tree->indices);
  ParallelFor<B>("kdtree.output.large", build_nodes, [=] SHEER_CPU_GPU(int64_t i) {
    if (kind[i] != kSmallRootKind) out[addr[i]] = KdNode::Interior(int(kind[i]), split[i], addr[child[i] + 1]);
  });
  const uint32_t* sr_node = Data(z.sr_node);
  const uint32_t* node_budget = Data(z.sr_node_budget);
  const uint32_t* ref_budget = Data(z.sr_ref_budget);
  const KdNode* sub_nodes = Data(z.sub_nodes);
  const uint32_t* sub_refs = Data(z.sub_refs);
  ParallelFor<B>("kdtree.output.small", z.sr_cell.size(), [=] SHEER_CPU_GPU(int64_t r) {
    uint32_t id = sr_node[r];
    uint32_t base = addr[id], refs_base = ref_offset[id];
    const KdNode* src = sub_nodes + node_budget[r];
    for (uint32_t k = 0; k < nodes_used[r]; ++k) {
      KdNode n = src[k];
      out[base + k] = n.IsLeaf() ? KdNode::Leaf(n.TriangleCount(), n.TriangleOffset() + refs_base)
                                 : KdNode::Interior(n.Axis(), n.Split(), n.RightChild() + base);
    }
    const uint32_t* refs = sub_refs + ref_budget[r];
    for (uint32_t k = 0; k < refs_used[r]; ++k) indices[refs_base + k] = refs[k];
  });
}

}  // namespace zhou

template <class B>
ZhouBuilder<B>::ZhouBuilder() : buffers_(new ZhouBuffers<B>) {}

template <class B>
ZhouBuilder<B>::~ZhouBuilder() = default;

template <class B>
void ZhouBuilder<B>::Build(const TriangleView& tris, KdTree<B>* tree) {
  using namespace zhou;
  ZhouBuffers<B>& z = *buffers_;
  KdBuildStats stats;
  stats.triangles = tris.count;
  auto t_start = Clock::now();

  // Init
  Aabb root = InitStage<B>(tris, z);
  tree->bounds = root;
  z.sr_cell.resize(0);
  for (auto* v : {&z.sr_first, &z.sr_count, &z.sr_depth, &z.sr_node, &z.sref_tri}) v->resize(0);
  z.sref_box.resize(0);
  z.bn_kind.resize(1);
  z.bn_child.resize(1);
  z.bn_split.resize(1);
  z.level_begin.assign({0, 1});
  uint32_t nodes = 0, chunks = 0, refs = tris.count;
  if (tris.count > kLargeNodeSize) {
    nodes = 1;
    chunks = (refs + kBinChunk - 1) / kBinChunk;
    GrowTo(z.act_id[0], 1);
    GrowTo(z.act_first[0], 2);
    GrowTo(z.act_depth[0], 1);
    GrowTo(z.act_bad[0], 1);
    GrowTo(z.act_cell[0], 1);
    GrowTo(z.act_tight[0], 1);
    GrowTo(z.act_chunk_first[0], 2);
    GrowTo(z.chunk_node[0], chunks);
    uint32_t *id = Data(z.act_id[0]), *first = Data(z.act_first[0]), *depth = Data(z.act_depth[0]),
             *bad = Data(z.act_bad[0]), *chunk_first = Data(z.act_chunk_first[0]), *chunk_node = Data(z.chunk_node[0]);
    Aabb *cell = Data(z.act_cell[0]), *tight = Data(z.act_tight[0]);
    ParallelFor<B>("kdtree.init.root", 1, [=] SHEER_CPU_GPU(int64_t) {
      id[0] = 0;
      first[0] = 0;
      first[1] = refs;
      depth[0] = 0;
      bad[0] = 0;
      cell[0] = root;
      tight[0] = root;
      chunk_first[0] = 0;
      chunk_first[1] = chunks;
    });
    ParallelFor<B>("kdtree.init.chunks", chunks, [=] SHEER_CPU_GPU(int64_t c) { chunk_node[c] = 0; });
  } else {
    // Few triangles: the root is a small root
    for (auto* v : {&z.sr_first, &z.sr_count, &z.sr_depth, &z.sr_node}) v->resize(1);
    z.sr_cell.resize(1);
    z.sref_tri.resize(refs);
    z.sref_box.resize(refs);
    thrust::copy(B::Policy(), Data(z.ref_tri[0]), Data(z.ref_tri[0]) + refs, Data(z.sref_tri));
    thrust::copy(B::Policy(), Data(z.ref_box[0]), Data(z.ref_box[0]) + refs, Data(z.sref_box));
    uint32_t *kind = Data(z.bn_kind), *child = Data(z.bn_child), *first = Data(z.sr_first), *count = Data(z.sr_count),
             *depth = Data(z.sr_depth), *node = Data(z.sr_node);
    Aabb* cell = Data(z.sr_cell);
    ParallelFor<B>("kdtree.init.root", 1, [=] SHEER_CPU_GPU(int64_t) {
      kind[0] = kSmallRootKind;
      child[0] = 0;
      first[0] = 0;
      count[0] = refs;
      depth[0] = 0;
      node[0] = 0;
      cell[0] = root;
    });
  }
  auto t_init = Clock::now();

  // Large-node stage, breadth first
  int cur = 0;
  uint32_t child_base = 1;
  uint64_t max_refs = uint64_t(kMaxReferencesPerTriangle) * tris.count + 1024;
  while (nodes > 0) {
    if (refs + z.sref_tri.size() > max_refs) {
      HandOffLevel<B>(z, cur, nodes, refs);
      break;
    }
    uint32_t next_refs = 0, next_chunks = 0;
    uint32_t next = LargeNodeLevel<B>(tris, z, cur, nodes, chunks, refs, child_base, &next_refs, &next_chunks);
    child_base += 2 * nodes;
    z.level_begin.push_back(child_base);
    nodes = next;
    chunks = next_chunks;
    refs = next_refs;
    cur ^= 1;
    stats.large_levels++;
  }
  auto t_large = Clock::now();

  SmallNodeStage<B>(tris, perfect_splits, z);
  auto t_small = Clock::now();

  OutputStage<B>(z, tree);
  auto t_output = Clock::now();

  // Statistics
  stats.nodes = uint32_t(tree->nodes.size());
  stats.small_roots = uint32_t(z.sr_cell.size());
  if (shape_statistics) {
    z.host_nodes = tree->nodes;
    KdTreeShape shape = AnalyzeKdTree(z.host_nodes.data(), stats.nodes, uint32_t(tree->indices.size()), root);
    stats.leaves = shape.leaves;
    stats.depth = shape.depth;
    stats.references = shape.references;
    stats.refs_per_triangle = tris.count ? double(shape.references) / tris.count : 0;
    stats.sah_cost = shape.sah_cost;
  }
  stats.init_ms = Milliseconds(t_start, t_init);
  stats.large_ms = Milliseconds(t_init, t_large);
  stats.small_ms = Milliseconds(t_large, t_small);
  stats.output_ms = Milliseconds(t_small, t_output);
  stats.total_ms = Milliseconds(t_start, t_output);
  tree->stats = stats;
}

}  // namespace sheer
