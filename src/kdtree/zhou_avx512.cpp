// The Zhou build's loops in AVX-512 lanes (zhou_lanes.h). The sweep: sixteen planes at a time,
// each plane's counts by the vector popcount, its area terms, lower bound and cost with the scalar
// sweep's float operations in the same order (this unit is built without fused multiply-adds),
// then the sixteen taken as the scalar sweep takes them one by one (stop at the first whose bound
// reaches the best so far, keep each owned plane that beats it) in lanes too, by running minima
// (a branch per plane mispredicted); the first sixteen planes of all three axes are scored before
// the first axis is taken, since only the taking waits for the best so far. The tally: sixteen
// boxes at a time, each lane's nearest plane and side test as PlanesBelow computes them, then the
// counts one by one. The sort: each face's rank, the number of faces below it, sixteen faces at a
// time; a face's plane is the slot of its rank (equal faces share one), and the planes are the
// filled slots in order.
#include "kdtree/zhou_lanes.h"

#include "kdtree/kdtree.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>

SHEER_TARGET_BEGIN("avx512f,avx512dq,avx512vl,avx512vpopcntdq")

namespace sheer {
namespace zhou {

namespace {

// Sixteen planes [k, k + 16) of an axis (those before end), scored: per plane the triangles below
// and above, the lower bound and the cost, with the scalar sweep's float operations in order, and
// the running minimum of the owned planes' costs up to each (by four shifts), none of which
// depends on the best so far.
struct SweepBlock {
  __m512 below, above, bound, cost, min_to;
  unsigned owned, lanes;
};

inline SweepBlock ScoreBlock(const SweepAxis& a, int k, int end) {
  const __m512i plain = _mm512_set1_epi64(int64_t(a.plain));
  const __m512 two = _mm512_set1_ps(2.0f), infinity = _mm512_set1_ps(kInfinity);
  const __m512 traversal = _mm512_set1_ps(kTraversalCost), intersect = _mm512_set1_ps(kIntersectCost);
  const __m512 face = _mm512_set1_ps(a.face), perimeter = _mm512_set1_ps(a.perimeter);
  // The popcounts of eight planes' masks of triangles in the node, as floats
  auto counts = [&](const uint64_t* masks, __mmask8 m) {
    return _mm512_cvtepi64_ps(_mm512_popcnt_epi64(_mm512_and_si512(_mm512_maskz_loadu_epi64(m, masks), plain)));
  };
  // Lane j - d (lane 0 where j < d)
  const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  auto back = [&](int d) {
    return _mm512_max_epi32(_mm512_sub_epi32(lane, _mm512_set1_epi32(d)), _mm512_setzero_si512());
  };
  SweepBlock b;
  int n = end - k < 0 ? 0 : end - k < 16 ? end - k : 16;
  b.lanes = (1u << n) - 1;
  __mmask8 m0 = __mmask8(b.lanes), m1 = __mmask8(b.lanes >> 8);
  b.below = _mm512_insertf32x8(_mm512_castps256_ps512(counts(a.below + k, m0)), counts(a.below + k + 8, m1), 1);
  b.above = _mm512_insertf32x8(_mm512_castps256_ps512(counts(a.above + k, m0)), counts(a.above + k + 8, m1), 1);
  b.owned = unsigned(_mm512_mask_test_epi64_mask(m0, _mm512_maskz_loadu_epi64(m0, a.owner + k), plain)) |
            unsigned(_mm512_mask_test_epi64_mask(m1, _mm512_maskz_loadu_epi64(m1, a.owner + k + 8), plain)) << 8;
  __m512 s = _mm512_maskz_loadu_ps(__mmask16(b.lanes), a.pos + k);
  // 2 (face + perimeter (s - lo)), and the same above
  __m512 area_below =
      _mm512_mul_ps(two, _mm512_add_ps(face, _mm512_mul_ps(perimeter, _mm512_sub_ps(s, _mm512_set1_ps(a.lo)))));
  __m512 area_above =
      _mm512_mul_ps(two, _mm512_add_ps(face, _mm512_mul_ps(perimeter, _mm512_sub_ps(_mm512_set1_ps(a.hi), s))));
  __m512 nb_area = _mm512_mul_ps(b.below, area_below);
  b.bound = _mm512_add_ps(traversal, _mm512_mul_ps(nb_area, _mm512_set1_ps(a.bound)));
  __m512 sum = _mm512_add_ps(nb_area, _mm512_mul_ps(b.above, area_above));
  b.cost = _mm512_add_ps(traversal, _mm512_mul_ps(_mm512_mul_ps(intersect, sum), _mm512_set1_ps(a.inv_area)));
  __m512 min_to = _mm512_mask_mov_ps(infinity, __mmask16(b.owned), b.cost);
  min_to = _mm512_min_ps(min_to, _mm512_mask_permutexvar_ps(infinity, 0xfffe, back(1), min_to));
  min_to = _mm512_min_ps(min_to, _mm512_mask_permutexvar_ps(infinity, 0xfffc, back(2), min_to));
  min_to = _mm512_min_ps(min_to, _mm512_mask_permutexvar_ps(infinity, 0xfff0, back(4), min_to));
  b.min_to = _mm512_min_ps(min_to, _mm512_mask_permutexvar_ps(infinity, 0xff00, back(8), min_to));
  return b;
}

// Takes a block's planes as the scalar sweep takes them one by one: the best before plane j is the
// running minimum before it or the best so far; the sweep stops at the first plane whose bound
// reaches that, and the best is the last plane before it to beat it. Returns whether it stopped.
inline bool TakeBlock(const SweepBlock& b, int k, SweepBest* best) {
  const __m512 infinity = _mm512_set1_ps(kInfinity);
  const __m512i back1 = _mm512_setr_epi32(0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14);
  __m512 before =
      _mm512_min_ps(_mm512_mask_permutexvar_ps(infinity, 0xfffe, back1, b.min_to), _mm512_set1_ps(best->cost));
  unsigned stop = unsigned(_mm512_cmp_ps_mask(b.bound, before, _CMP_GE_OQ)) | (~b.lanes & 0xffffu) | 0x10000u;
  unsigned before_stop = (1u << __builtin_ctz(stop)) - 1;
  unsigned better = b.owned & unsigned(_mm512_cmp_ps_mask(b.cost, before, _CMP_LT_OQ)) & before_stop;
  if (better) {
    int j = 31 - __builtin_clz(better);
    alignas(64) float costs[16], below[16], above[16];
    _mm512_store_ps(costs, b.cost);
    _mm512_store_ps(below, b.below);
    _mm512_store_ps(above, b.above);
    *best = {costs[j], k + j, int(below[j]), int(above[j])};
  }
  return before_stop < b.lanes;
}

}  // namespace

void SweepAxesAvx512(const SweepNode& node, SweepBest* best, int* axis) {
  // The first sixteen planes of each axis the node's cost lets through scored before any is taken
  // (their operations overlap; an axis a better split found before it skips wastes its block), then
  // the axes taken one after another (an axis not scored is skipped there too: the best only falls)
  SweepBlock first[3];
  for (int a = 0; a < 3; ++a)
    if (node.floor[a] < best->cost) first[a] = ScoreBlock(node.axis[a], node.begin[a], node.end[a]);
  for (int a = 0; a < 3; ++a) {
    if (node.floor[a] >= best->cost) continue;
    SweepBest found{best->cost, -1, 0, 0};
    bool stopped = TakeBlock(first[a], node.begin[a], &found);
    for (int k = node.begin[a] + 16; !stopped && k < node.end[a]; k += 16)
      stopped = TakeBlock(ScoreBlock(node.axis[a], k, node.end[a]), k, &found);
    if (found.k >= 0) {
      *best = found;
      *axis = a;
    }
  }
}

namespace {

// PlanesBelow for sixteen values x (their offsets f in bins), or_equal per lane, of one axis.
__m512i PlanesBelow16(const float* planes, __m512 f, __m512 x, __mmask16 or_equal) {
  const __m512 g = _mm512_add_ps(f, _mm512_set1_ps(0.5f));
  __mmask16 above_lo = _mm512_cmp_ps_mask(g, _mm512_setzero_ps(), _CMP_GT_OQ);
  __mmask16 below_hi = _mm512_cmp_ps_mask(g, _mm512_set1_ps(float(kLargeBins)), _CMP_LT_OQ);
  __m512i n = _mm512_maskz_cvttps_epi32(above_lo & below_hi, g);
  n = _mm512_mask_mov_epi32(n, above_lo & ~below_hi, _mm512_set1_epi32(kLargeBins));
  // planes[n]: the first 32 by a two-register permute, the last (+inf) apart
  static_assert(kLargeBins == 32, "two registers of sixteen planes, then the sentinel");
  __m512 p = _mm512_permutex2var_ps(_mm512_loadu_ps(planes), n, _mm512_loadu_ps(planes + 16));
  p = _mm512_mask_mov_ps(p, _mm512_cmpeq_epi32_mask(n, _mm512_set1_epi32(kLargeBins)),
                         _mm512_set1_ps(planes[kLargeBins]));
  __mmask16 side =
      (or_equal & _mm512_cmp_ps_mask(p, x, _CMP_LE_OQ)) | (~or_equal & _mm512_cmp_ps_mask(p, x, _CMP_LT_OQ));
  __m512i below = _mm512_sub_epi32(n, _mm512_set1_epi32(1));
  return _mm512_mask_add_epi32(below, side, below, _mm512_set1_epi32(1));
}

// Face c of sixteen consecutive boxes, from their 96 floats in six registers r: face c of box j is
// float 6 j + c, in register pair (6 j + c) / 32, at (6 j + c) % 32 within it.
struct BoxFaces16 {
  __m512i index[6];
  __mmask16 in_pair1[6], in_pair2[6];
};

void MakeBoxFaces16(BoxFaces16* f) {
  static_assert(sizeof(Aabb) == 6 * sizeof(float), "a box is its six floats");
  for (int c = 0; c < 6; ++c) {
    __m512i at =
        _mm512_add_epi32(_mm512_mullo_epi32(_mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15),
                                            _mm512_set1_epi32(6)),
                         _mm512_set1_epi32(c));
    f->index[c] = _mm512_and_si512(at, _mm512_set1_epi32(31));
    __m512i pair = _mm512_srli_epi32(at, 5);
    f->in_pair1[c] = _mm512_cmpeq_epi32_mask(pair, _mm512_set1_epi32(1));
    f->in_pair2[c] = _mm512_cmpeq_epi32_mask(pair, _mm512_set1_epi32(2));
  }
}

// The 96 floats of boxes[0, 16) in six registers.
void LoadBoxes16(const Aabb* boxes, __m512* r) {
  const float* f = &boxes[0].lo.x;
  for (int q = 0; q < 6; ++q) r[q] = _mm512_loadu_ps(f + 16 * q);
}

// Face c of the sixteen boxes loaded into r.
__m512 Face16(const BoxFaces16& f, const __m512* r, int c) {
  __m512 v = _mm512_permutex2var_ps(r[0], f.index[c], r[1]);
  v = _mm512_mask_mov_ps(v, f.in_pair1[c], _mm512_permutex2var_ps(r[2], f.index[c], r[3]));
  return _mm512_mask_mov_ps(v, f.in_pair2[c], _mm512_permutex2var_ps(r[4], f.index[c], r[5]));
}

}  // namespace

void TallyBinsAvx512(const BinPlanes& p, const Aabb* boxes, uint32_t begin, uint32_t end, BinTally* t) {
  BoxFaces16 faces;
  MakeBoxFaces16(&faces);
  // Box j of sixteen counts in tally j % kParts, summed at the end: neighbouring boxes often fall
  // in the same bin, and one tally's increments of a counter would each wait for the last
  constexpr int kParts = 8;
  BinTally part[kParts] = {};
  uint32_t k = begin;
  for (; k + 16 <= end; k += 16) {
    __m512 r[6];
    LoadBoxes16(boxes + k, r);
    alignas(64) int32_t below[3][16], not_above[3][16];
    for (int a = 0; a < 3; ++a) {
      __m512 lo = Face16(faces, r, a), hi = Face16(faces, r, 3 + a);
      __m512 low_face = _mm512_set1_ps(p.lo[a]), scale = _mm512_set1_ps(p.scale[a]);
      __mmask16 thick = _mm512_cmp_ps_mask(lo, hi, _CMP_NEQ_UQ);  // lo != hi
      _mm512_store_epi32(below[a],
                         PlanesBelow16(p.planes[a], _mm512_mul_ps(_mm512_sub_ps(lo, low_face), scale), lo, thick));
      _mm512_store_epi32(not_above[a],
                         PlanesBelow16(p.planes[a], _mm512_mul_ps(_mm512_sub_ps(hi, low_face), scale), hi, 0));
    }
    for (int j = 0; j < 16; j += kParts)
      for (int a = 0; a < 3; ++a)
        for (int x = 0; x < kParts; ++x) {
          ++part[x].first_below[a][below[a][j + x]];
          ++part[x].first_not_above[a][not_above[a][j + x]];
        }
  }
  for (const BinTally& u : part)
    for (int a = 0; a < 3; ++a)
      for (int q = 0; q < kLargeBins; ++q) {
        t->first_below[a][q] += u.first_below[a][q];
        t->first_not_above[a][q] += u.first_not_above[a][q];
      }
  TallyBins(p, boxes, k, end, t);
}

SideCounts ClassifySidesAvx512(const Aabb* boxes, uint32_t begin, uint32_t end, int axis, float split, uint8_t* side,
                               uint32_t* straddling) {
  BoxFaces16 faces;
  MakeBoxFaces16(&faces);
  const __m512 s = _mm512_set1_ps(split);
  SideCounts n = {0, 0, 0};
  uint32_t k = begin;
  for (; k + 16 <= end; k += 16) {
    __m512 r[6];
    LoadBoxes16(boxes + k, r);
    __m512 lo = Face16(faces, r, axis), hi = Face16(faces, r, 3 + axis);
    // GoesBelow and GoesAbove
    unsigned below = unsigned(_mm512_cmp_ps_mask(lo, s, _CMP_LT_OQ)) |
                     unsigned(_mm512_cmp_ps_mask(lo, s, _CMP_EQ_OQ) & _mm512_cmp_ps_mask(hi, s, _CMP_EQ_OQ));
    unsigned above = _mm512_cmp_ps_mask(hi, s, _CMP_GT_OQ);
    __m512i sides = _mm512_or_si512(_mm512_maskz_mov_epi32(__mmask16(below), _mm512_set1_epi32(kSideBelow)),
                                    _mm512_maskz_mov_epi32(__mmask16(above), _mm512_set1_epi32(kSideAbove)));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(side + k), _mm512_cvtepi32_epi8(sides));
    unsigned both = below & above;
    n.below += uint32_t(__builtin_popcount(below & ~both));
    n.above += uint32_t(__builtin_popcount(above & ~both));
    for (; both; both &= both - 1) straddling[n.straddling++] = k + uint32_t(__builtin_ctz(both));
  }
  SideCounts rest = ClassifySides(boxes, k, end, axis, split, side, straddling + n.straddling);
  return {n.below + rest.below, n.above + rest.above, n.straddling + rest.straddling};
}

int SortPlanesAvx512(const Aabb* boxes, int n, int axis, float* pos, uint64_t* starts, uint64_t* ends) {
  // Face i: box i / 2's low face (i even) or high face (i odd), the scalar sort's order
  constexpr int kMaxFaces = 128;
  alignas(64) float face[kMaxFaces];
  alignas(64) int32_t rank[kMaxFaces];
  int faces = 2 * n;
  for (int j = 0; j < n; ++j) {
    face[2 * j] = boxes[j].lo[axis];
    face[2 * j + 1] = boxes[j].hi[axis];
  }
  const __m512i one = _mm512_set1_epi32(1);
  for (int g = 0; g < faces; g += 16) {
    __mmask16 lanes = faces - g >= 16 ? __mmask16(0xffff) : __mmask16((1u << (faces - g)) - 1);
    __m512 x = _mm512_maskz_load_ps(lanes, face + g);
    // Two counts, each over every other face, for two chains of additions
    __m512i below0 = _mm512_setzero_si512(), below1 = _mm512_setzero_si512();
    int i = 0;
    for (; i + 2 <= faces; i += 2) {
      below0 = _mm512_mask_add_epi32(below0, _mm512_cmp_ps_mask(_mm512_set1_ps(face[i]), x, _CMP_LT_OQ), below0, one);
      below1 =
          _mm512_mask_add_epi32(below1, _mm512_cmp_ps_mask(_mm512_set1_ps(face[i + 1]), x, _CMP_LT_OQ), below1, one);
    }
    _mm512_store_epi32(rank + g, _mm512_add_epi32(below0, below1));
  }
  // Each face writes its rank's slot (faces of equal value have the same rank), in reverse so that
  // the last to write a slot's value is the first face of that value; no branch
  alignas(64) float slot_pos[kMaxFaces];
  alignas(64) uint64_t slot_mask[2][kMaxFaces];  // the boxes starting and ending there
  for (int r = 0; r < faces; r += 8) {
    _mm512_store_epi64(slot_mask[0] + r, _mm512_setzero_si512());
    _mm512_store_epi64(slot_mask[1] + r, _mm512_setzero_si512());
  }
  uint64_t filled[2] = {0, 0};
  for (int i = faces - 1; i >= 0; --i) {
    int r = rank[i];
    slot_pos[r] = face[i];
    slot_mask[i & 1][r] |= uint64_t(1) << (i >> 1);
    filled[r >> 6] |= uint64_t(1) << (r & 63);
  }
  // The filled slots in order, sixteen slots at a time compressed
  int m = 0;
  for (int r = 0; r < faces; r += 16) {
    __mmask16 f = __mmask16(filled[r >> 6] >> (r & 63));
    int count = __builtin_popcount(unsigned(f));
    __m512 p = _mm512_maskz_compress_ps(f, _mm512_maskz_load_ps(f, slot_pos + r));
    _mm512_mask_storeu_ps(pos + m, __mmask16((1u << count) - 1), p);
    for (int h = 0; h < 2; ++h) {
      __mmask8 fh = __mmask8(unsigned(f) >> (8 * h));
      __mmask8 out = __mmask8((1u << __builtin_popcount(unsigned(fh))) - 1);
      __m512i s0 = _mm512_maskz_compress_epi64(fh, _mm512_maskz_load_epi64(fh, slot_mask[0] + r + 8 * h));
      __m512i s1 = _mm512_maskz_compress_epi64(fh, _mm512_maskz_load_epi64(fh, slot_mask[1] + r + 8 * h));
      _mm512_mask_storeu_epi64(starts + m, out, s0);
      _mm512_mask_storeu_epi64(ends + m, out, s1);
      m += __builtin_popcount(unsigned(fh));
    }
  }
  return m;
}

}  // namespace zhou
}  // namespace sheer

SHEER_TARGET_END()

#endif
