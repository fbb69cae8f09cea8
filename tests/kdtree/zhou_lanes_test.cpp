// The Zhou build's loops in AVX-512 lanes (kdtree/zhou_lanes.h) give the scalar loops' results bit
// for bit: the small stage's sweep of a node's three axes (sixteen planes at a time: best axis,
// plane, cost, index and counts), its sort of the candidate planes (sixteen faces ranked at a
// time: every plane and mask) and the large stage's tally and classification of a chunk's boxes
// (sixteen at a time: every count, side and straddling box).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "base/rng.h"
#include "kdtree/zhou_impl.h"

namespace sheer::zhou {
namespace {

// A small node along one axis: up to 64 triangles' extents in [0, 1) (some flat, some sharing
// faces, as a grid's do), the sorted distinct planes of their faces, and per plane the masks of the
// triangles below (lo < s, or flat at s), above (hi > s) and owning it (a face at s).
struct SweepCase {
  std::vector<float> pos;
  std::vector<uint64_t> below, above, owner;
  SweepAxis axis;
};

SweepCase MakeCase(Rng& rng) {
  SweepCase c;
  int n = 1 + int(rng.NextU32() % 64);
  std::vector<float> lo(static_cast<size_t>(n)), hi(static_cast<size_t>(n));
  for (int t = 0; t < n; ++t) {
    float a = float(rng.NextU32() % 40) / 40.0f, b = rng.Uniform() < 0.2f ? a : float(rng.NextU32() % 40) / 40.0f;
    lo[size_t(t)] = std::min(a, b);
    hi[size_t(t)] = std::max(a, b);
  }
  c.pos = lo;
  c.pos.insert(c.pos.end(), hi.begin(), hi.end());
  std::sort(c.pos.begin(), c.pos.end());
  c.pos.erase(std::unique(c.pos.begin(), c.pos.end()), c.pos.end());
  for (float s : c.pos) {
    uint64_t b = 0, a = 0, o = 0;
    for (int t = 0; t < n; ++t) {
      uint64_t bit = uint64_t(1) << t;
      if (lo[size_t(t)] < s || (lo[size_t(t)] == s && hi[size_t(t)] == s)) b |= bit;
      if (hi[size_t(t)] > s) a |= bit;
      if (lo[size_t(t)] == s || hi[size_t(t)] == s) o |= bit;
    }
    c.below.push_back(b);
    c.above.push_back(a);
    c.owner.push_back(o);
  }
  uint64_t all = n == 64 ? ~uint64_t(0) : (uint64_t(1) << n) - 1;
  uint64_t plain = rng.Uniform() < 0.5f ? all : all & (uint64_t(rng.NextU32()) << 32 | rng.NextU32());
  float face = 0.05f + rng.Uniform(), perimeter = 0.5f + rng.Uniform();
  float area = 2 * (face + perimeter);
  c.axis = {c.pos.data(),
            c.below.data(),
            c.above.data(),
            c.owner.data(),
            plain,
            -0.01f,
            1.01f,
            face,
            perimeter,
            1.0f / area,
            kIntersectCost / area * (1 - 1e-5f)};
  return c;
}

// A node of three such axes, each with a random range of its planes and a floor that skips it
// now and then, from a best so far that is a leaf's cost or lower (stopping sweeps early).
TEST(SmallSweep, LanesGiveTheScalarSweepBitForBit) {
  if (!ZhouLoopsInLanes()) GTEST_SKIP() << "this CPU has no AVX-512 popcount: the CPU sweeps one plane at a time";
  Rng rng(2024);
  int found = 0, none = 0, later_axis = 0, mismatches = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    SweepCase c[3] = {MakeCase(rng), MakeCase(rng), MakeCase(rng)};
    SweepNode node;
    for (int a = 0; a < 3; ++a) {
      int planes = int(c[a].pos.size());
      node.axis[a] = c[a].axis;
      node.begin[a] = int(rng.NextU32() % uint32_t(planes));
      node.end[a] = node.begin[a] + int(rng.NextU32() % uint32_t(planes - node.begin[a] + 1));
      node.floor[a] = kTraversalCost + (rng.Uniform() < 0.8f ? 0.0f : 64 * rng.Uniform());
    }
    float start = float(__builtin_popcountll(c[0].axis.plain)) * (rng.Uniform() < 0.5f ? 1.0f : rng.Uniform());
    SweepBest scalar{start, -1, 0, 0}, lanes{start, -1, 0, 0};
    int scalar_axis = -1, lanes_axis = -1;
    SweepAxes(node, &scalar, &scalar_axis);
    SweepAxesAvx512(node, &lanes, &lanes_axis);
    bool same = std::memcmp(&scalar.cost, &lanes.cost, sizeof(float)) == 0 && scalar.k == lanes.k &&
                scalar.below == lanes.below && scalar.above == lanes.above && scalar_axis == lanes_axis;
    if (!same && mismatches++ == 0)
      ADD_FAILURE() << "trial " << trial << ": scalar axis " << scalar_axis << " k " << scalar.k << " cost "
                    << scalar.cost << ", lanes axis " << lanes_axis << " k " << lanes.k << " cost " << lanes.cost;
    (scalar.k >= 0 ? found : none)++;
    later_axis += scalar_axis > 0;
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(found, 500) << "too few sweeps found a plane";
  EXPECT_GT(none, 100) << "too few sweeps found none";
  EXPECT_GT(later_axis, 300) << "too few nodes split on a later axis than the first";
}

// A large node's planes over a tight box and a chunk of boxes: on a grid of the bin width (faces on
// the planes, as a curtain's are), flat ones, boxes reaching beyond the tight box, and a flat
// tight axis (no bins). (The build never sees a NaN: the scene loader rejects such vertices.)
TEST(LargeBins, LanesGiveTheScalarTallyBitForBit) {
  if (!ZhouLoopsInLanes()) GTEST_SKIP() << "this CPU has no AVX-512: the CPU tallies one box at a time";
  Rng rng(2008);
  int mismatches = 0, on_planes = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    Aabb tight;
    for (int a = 0; a < 3; ++a) {
      float lo = rng.Uniform() * 4 - 2, extent = rng.Uniform() < 0.1f ? 0.0f : 0.01f + rng.Uniform() * 3;
      tight.lo[a] = lo;
      tight.hi[a] = lo + extent;
    }
    BinPlanes planes = MakeBinPlanes(tight);
    std::vector<Aabb> boxes(rng.NextU32() % 80);
    for (Aabb& b : boxes)
      for (int a = 0; a < 3; ++a) {
        float lo, hi;
        if (rng.Uniform() < 0.5f) {  // faces on the planes
          lo = planes.planes[a][1 + rng.NextU32() % kLargePlanes];
          hi = rng.Uniform() < 0.3f ? lo : planes.planes[a][1 + rng.NextU32() % kLargePlanes];
          ++on_planes;
        } else {
          float extent = tight.hi[a] - tight.lo[a];
          lo = tight.lo[a] + extent * (rng.Uniform() * 1.2f - 0.1f);
          hi = lo + (rng.Uniform() < 0.2f ? 0.0f : extent * rng.Uniform() * 0.3f);
        }
        b.lo[a] = std::min(lo, hi);
        b.hi[a] = std::max(lo, hi);
      }
    uint32_t begin = boxes.empty() ? 0 : rng.NextU32() % uint32_t(boxes.size());
    BinTally scalar = {}, lanes = {};
    TallyBins(planes, boxes.data(), begin, uint32_t(boxes.size()), &scalar);
    TallyBinsAvx512(planes, boxes.data(), begin, uint32_t(boxes.size()), &lanes);
    if (std::memcmp(&scalar, &lanes, sizeof(BinTally)) != 0 && mismatches++ == 0)
      ADD_FAILURE() << "trial " << trial << ": " << boxes.size() - begin << " boxes tally differently";
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(on_planes, 100000) << "too few faces on the planes";
}

// A large node's chunk of boxes and a plane: faces on the plane (flat boxes in it among them), on
// either side and across it, any count (the lanes' remainder too), any axis.
TEST(LargeSides, LanesGiveTheScalarClassificationBitForBit) {
  if (!ZhouLoopsInLanes()) GTEST_SKIP() << "this CPU has no AVX-512: the CPU classifies one box at a time";
  Rng rng(1);
  int mismatches = 0, on_plane = 0, straddling = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    int axis = int(rng.NextU32() % 3);
    float split = rng.Uniform() < 0.1f ? 0.0f : rng.Uniform() * 2 - 1;
    std::vector<Aabb> boxes(rng.NextU32() % 300);
    for (Aabb& b : boxes)
      for (int a = 0; a < 3; ++a) {
        auto face = [&] { return rng.Uniform() < 0.3f ? split : rng.Uniform() * 2 - 1; };
        float lo = face(), hi = rng.Uniform() < 0.2f ? lo : face();
        b.lo[a] = std::min(lo, hi);
        b.hi[a] = std::max(lo, hi);
        on_plane += a == axis && (b.lo[a] == split || b.hi[a] == split);
      }
    uint32_t begin = boxes.empty() ? 0 : rng.NextU32() % uint32_t(boxes.size()), end = uint32_t(boxes.size());
    std::vector<uint8_t> side[2] = {std::vector<uint8_t>(end, 0xff), std::vector<uint8_t>(end, 0xff)};
    std::vector<uint32_t> across[2] = {std::vector<uint32_t>(end + 1), std::vector<uint32_t>(end + 1)};
    SideCounts scalar = ClassifySides(boxes.data(), begin, end, axis, split, side[0].data(), across[0].data());
    SideCounts lanes = ClassifySidesAvx512(boxes.data(), begin, end, axis, split, side[1].data(), across[1].data());
    across[0].resize(scalar.straddling);
    across[1].resize(lanes.straddling);
    bool same =
        scalar.below == lanes.below && scalar.above == lanes.above && side[0] == side[1] && across[0] == across[1];
    if (!same && mismatches++ == 0)
      ADD_FAILURE() << "trial " << trial << ": " << end - begin << " boxes classify differently (below " << scalar.below
                    << " / " << lanes.below << ", above " << scalar.above << " / " << lanes.above << ", across "
                    << scalar.straddling << " / " << lanes.straddling << ")";
    straddling += int(scalar.straddling);
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(on_plane, 50000) << "too few faces on the plane";
  EXPECT_GT(straddling, 20000) << "too few boxes across the plane";
}

// A small root's boxes along one axis: faces on a coarse grid (neighbours share them), flat boxes,
// and faces at -0 and +0, which merge into one plane that keeps the first face's sign. Both sorts
// give strictly increasing planes, each box's low face in one plane's starts and its high face in
// one plane's ends, and the lanes the scalar sort's planes bit for bit.
TEST(SmallPlanes, LanesGiveTheScalarSortBitForBit) {
  constexpr int kMax = 2 * int(kLargeNodeSize);
  Rng rng(6);
  int mismatches = 0, bad = 0, signed_zeros = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    int n = 1 + int(rng.NextU32() % kLargeNodeSize), axis = int(rng.NextU32() % 3);
    float grid = rng.Uniform() < 0.5f ? 8.0f : 200.0f;
    std::vector<Aabb> boxes(static_cast<size_t>(n));
    for (Aabb& b : boxes) {
      auto face = [&] {
        float x = float(int(rng.NextU32() % uint32_t(grid)) - int(grid) / 2) / grid;
        return x == 0 && rng.Uniform() < 0.5f ? -0.0f : x;
      };
      float lo = face(), hi = rng.Uniform() < 0.2f ? lo : face();
      b.lo[axis] = std::min(lo, hi);
      b.hi[axis] = std::max(lo, hi);
      signed_zeros += std::signbit(b.lo[axis]) || std::signbit(b.hi[axis]);
    }
    float pos[2][kMax];
    uint64_t starts[2][kMax], ends[2][kMax];
    int m[2] = {SortPlanes(boxes.data(), n, axis, pos[0], starts[0], ends[0]), 0};
    for (int s = 0; s < 2 && s <= int(ZhouLoopsInLanes()); ++s) {
      if (s == 1) m[1] = SortPlanesAvx512(boxes.data(), n, axis, pos[1], starts[1], ends[1]);
      uint64_t started = 0, ended = 0;
      for (int k = 0; k < m[s]; ++k) {
        bad += k > 0 && !(pos[s][k - 1] < pos[s][k]);
        bad += (started & starts[s][k]) != 0 || (ended & ends[s][k]) != 0;
        started |= starts[s][k];
        ended |= ends[s][k];
        for (int j = 0; j < n; ++j) {
          uint64_t bit = uint64_t(1) << j;
          bad += bool(starts[s][k] & bit) != (boxes[size_t(j)].lo[axis] == pos[s][k]);
          bad += bool(ends[s][k] & bit) != (boxes[size_t(j)].hi[axis] == pos[s][k]);
        }
      }
      uint64_t all = n == 64 ? ~uint64_t(0) : (uint64_t(1) << n) - 1;
      bad += started != all || ended != all;
    }
    if (ZhouLoopsInLanes() &&
        (m[0] != m[1] || std::memcmp(pos[0], pos[1], sizeof(float) * size_t(m[0])) != 0 ||
         std::memcmp(starts[0], starts[1], sizeof(uint64_t) * size_t(m[0])) != 0 ||
         std::memcmp(ends[0], ends[1], sizeof(uint64_t) * size_t(m[0])) != 0) &&
        mismatches++ == 0)
      ADD_FAILURE() << "trial " << trial << ": " << n << " boxes sort differently";
  }
  EXPECT_EQ(bad, 0) << "planes out of order or a face in the wrong plane";
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(signed_zeros, 1000) << "too few faces at -0";
  if (!ZhouLoopsInLanes()) GTEST_SKIP() << "this CPU has no AVX-512: only the scalar sort was checked";
}

}  // namespace
}  // namespace sheer::zhou
