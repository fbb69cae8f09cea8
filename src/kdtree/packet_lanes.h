// The packet walks of packet.h for one lane width, SHEER_LANES: 4 (SSE2, included by packet.cpp),
// 8 (AVX2, packet_avx2.cpp) or 16 (AVX-512 F and DQ, packet_avx512.cpp), each time into its own
// namespace (lanes4, lanes8, lanes16), so the widths never share a symbol. The wider ones are
// compiled for their instruction set by a target pragma around this file's code alone: the
// headers included before it keep the default target, so no function a unit shares with others
// needs more than the baseline, and packet.cpp calls them only where the CPU has it. No include
// guard: it is meant to be included once per unit, after packet.h and the intrinsics' headers.
//
// Closest() and Transmittance() walk the rays rays[l] of the lanes l named by the bits of lanes;
// false, with nothing written, where the packet cannot be walked together (packet.h).

#if SHEER_LANES == 8
SHEER_TARGET_BEGIN("avx2")
#elif SHEER_LANES == 16
SHEER_TARGET_BEGIN("avx512f,avx512dq")
#endif

namespace sheer {
#if SHEER_LANES == 16
namespace lanes16 {
#elif SHEER_LANES == 8
namespace lanes8 {
#else
namespace lanes4 {
#endif

// The lanes: one AVX-512 register of sixteen floats, one AVX register of eight, or one SSE
// register of four. Comparisons are ordered (false with a NaN) but for VNeq, as SSE's, and give a
// Mask: AVX-512's mask register of a bit per lane (not moved into a register of lanes and back,
// which the walks waited on), else a register of all-ones lanes.
#if SHEER_LANES == 16
constexpr int kLanes = 16;
using Lanes = __m512;
using Mask = __mmask16;  // a bit per lane, as the comparisons give it
constexpr int kLaneAlign = 64;
inline Lanes VSet1(float x) { return _mm512_set1_ps(x); }
inline Lanes VZero() { return _mm512_setzero_ps(); }
inline Lanes VSplatBits(int32_t x) { return _mm512_castsi512_ps(_mm512_set1_epi32(x)); }
inline Lanes VAdd(Lanes a, Lanes b) { return _mm512_add_ps(a, b); }
inline Lanes VSub(Lanes a, Lanes b) { return _mm512_sub_ps(a, b); }
inline Lanes VMul(Lanes a, Lanes b) { return _mm512_mul_ps(a, b); }
inline Lanes VDiv(Lanes a, Lanes b) { return _mm512_div_ps(a, b); }
inline Lanes VMin(Lanes a, Lanes b) { return _mm512_mask_blend_ps(_mm512_cmp_ps_mask(a, b, _CMP_LT_OQ), b, a); }
inline Mask VLt(Lanes a, Lanes b) { return _mm512_cmp_ps_mask(a, b, _CMP_LT_OQ); }
inline Mask VLe(Lanes a, Lanes b) { return _mm512_cmp_ps_mask(a, b, _CMP_LE_OQ); }
inline Mask VGt(Lanes a, Lanes b) { return _mm512_cmp_ps_mask(a, b, _CMP_GT_OQ); }
inline Mask VEq(Lanes a, Lanes b) { return _mm512_cmp_ps_mask(a, b, _CMP_EQ_OQ); }
inline Mask VNeq(Lanes a, Lanes b) { return _mm512_cmp_ps_mask(a, b, _CMP_NEQ_UQ); }
inline Lanes VLoad(const float* p) { return _mm512_load_ps(p); }
inline Lanes VLoadU(const float* p) { return _mm512_loadu_ps(p); }
inline void VStore(float* p, Lanes a) { _mm512_store_ps(p, a); }
inline int Bits(Mask m) { return int(m); }
inline Mask MaskOf(int bits) { return Mask(bits); }
inline Mask And(Mask a, Mask b) { return Mask(a & b); }
inline Mask Or(Mask a, Mask b) { return Mask(a | b); }
inline Mask AndNot(Mask a, Mask b) { return Mask(~a & b); }
inline Lanes Select(Mask m, Lanes a, Lanes b) { return _mm512_mask_blend_ps(m, b, a); }
#elif SHEER_LANES == 8
constexpr int kLanes = 8;
using Lanes = __m256;
using Mask = Lanes;  // all-ones lanes
constexpr int kLaneAlign = 32;
inline Lanes VSet1(float x) { return _mm256_set1_ps(x); }
inline Lanes VZero() { return _mm256_setzero_ps(); }
inline Lanes VSplatBits(int32_t x) { return _mm256_castsi256_ps(_mm256_set1_epi32(x)); }
inline Lanes VAdd(Lanes a, Lanes b) { return _mm256_add_ps(a, b); }
inline Lanes VSub(Lanes a, Lanes b) { return _mm256_sub_ps(a, b); }
inline Lanes VMul(Lanes a, Lanes b) { return _mm256_mul_ps(a, b); }
inline Lanes VDiv(Lanes a, Lanes b) { return _mm256_div_ps(a, b); }
inline Lanes VMin(Lanes a, Lanes b) { return _mm256_min_ps(a, b); }
inline Mask VLt(Lanes a, Lanes b) { return _mm256_cmp_ps(a, b, _CMP_LT_OQ); }
inline Mask VLe(Lanes a, Lanes b) { return _mm256_cmp_ps(a, b, _CMP_LE_OQ); }
inline Mask VGt(Lanes a, Lanes b) { return _mm256_cmp_ps(a, b, _CMP_GT_OQ); }
inline Mask VEq(Lanes a, Lanes b) { return _mm256_cmp_ps(a, b, _CMP_EQ_OQ); }
inline Mask VNeq(Lanes a, Lanes b) { return _mm256_cmp_ps(a, b, _CMP_NEQ_UQ); }
inline Lanes VAnd(Lanes a, Lanes b) { return _mm256_and_ps(a, b); }
inline Lanes VOr(Lanes a, Lanes b) { return _mm256_or_ps(a, b); }
inline Lanes VAndNot(Lanes a, Lanes b) { return _mm256_andnot_ps(a, b); }
inline Lanes VLoad(const float* p) { return _mm256_load_ps(p); }
inline Lanes VLoadU(const float* p) { return _mm256_loadu_ps(p); }
inline void VStore(float* p, Lanes a) { _mm256_store_ps(p, a); }
inline int Bits(Mask m) { return _mm256_movemask_ps(m); }
inline Mask MaskOf(int bits) {
  __m256i lane_bit = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
  __m256i set = _mm256_and_si256(_mm256_set1_epi32(bits), lane_bit);
  return _mm256_castsi256_ps(_mm256_cmpeq_epi32(set, lane_bit));
}
#elif SHEER_LANES == 4
constexpr int kLanes = 4;
using Lanes = __m128;
using Mask = Lanes;  // all-ones lanes
constexpr int kLaneAlign = 16;
inline Lanes VSet1(float x) { return _mm_set1_ps(x); }
inline Lanes VZero() { return _mm_setzero_ps(); }
inline Lanes VSplatBits(int32_t x) { return _mm_castsi128_ps(_mm_set1_epi32(x)); }
inline Lanes VAdd(Lanes a, Lanes b) { return _mm_add_ps(a, b); }
inline Lanes VSub(Lanes a, Lanes b) { return _mm_sub_ps(a, b); }
inline Lanes VMul(Lanes a, Lanes b) { return _mm_mul_ps(a, b); }
inline Lanes VDiv(Lanes a, Lanes b) { return _mm_div_ps(a, b); }
inline Lanes VMin(Lanes a, Lanes b) { return _mm_min_ps(a, b); }
inline Mask VLt(Lanes a, Lanes b) { return _mm_cmplt_ps(a, b); }
inline Mask VLe(Lanes a, Lanes b) { return _mm_cmple_ps(a, b); }
inline Mask VGt(Lanes a, Lanes b) { return _mm_cmpgt_ps(a, b); }
inline Mask VEq(Lanes a, Lanes b) { return _mm_cmpeq_ps(a, b); }
inline Mask VNeq(Lanes a, Lanes b) { return _mm_cmpneq_ps(a, b); }
inline Lanes VAnd(Lanes a, Lanes b) { return _mm_and_ps(a, b); }
inline Lanes VOr(Lanes a, Lanes b) { return _mm_or_ps(a, b); }
inline Lanes VAndNot(Lanes a, Lanes b) { return _mm_andnot_ps(a, b); }
inline Lanes VLoad(const float* p) { return _mm_load_ps(p); }
inline Lanes VLoadU(const float* p) { return _mm_loadu_ps(p); }
inline void VStore(float* p, Lanes a) { _mm_store_ps(p, a); }
// Lane masks as bits (bit l: lane l) and as all-ones lanes.
inline int Bits(Mask m) { return _mm_movemask_ps(m); }
inline Mask MaskOf(int bits) {
  alignas(16) static const int32_t kMasks[16][4] = {{0, 0, 0, 0},   {-1, 0, 0, 0},   {0, -1, 0, 0},   {-1, -1, 0, 0},
                                                    {0, 0, -1, 0},  {-1, 0, -1, 0},  {0, -1, -1, 0},  {-1, -1, -1, 0},
                                                    {0, 0, 0, -1},  {-1, 0, 0, -1},  {0, -1, 0, -1},  {-1, -1, 0, -1},
                                                    {0, 0, -1, -1}, {-1, 0, -1, -1}, {0, -1, -1, -1}, {-1, -1, -1, -1}};
  return _mm_load_ps(reinterpret_cast<const float*>(kMasks[bits]));
}
#endif

#if SHEER_LANES != 16
inline Mask And(Mask a, Mask b) { return VAnd(a, b); }
inline Mask Or(Mask a, Mask b) { return VOr(a, b); }
inline Mask AndNot(Mask a, Mask b) { return VAndNot(a, b); }
// mask ? a : b, lane by lane.
inline Lanes Select(Mask mask, Lanes a, Lanes b) { return VOr(VAnd(mask, a), VAndNot(mask, b)); }
#endif

inline Mask Or(Mask a, Mask b, Mask c) { return Or(Or(a, b), c); }

// The packet prepared for the watertight test: one axis permutation for all lanes, each lane's
// origin, shear and direction, and each lane's prepared ray for the scalar rechecks (Lane).
// shared: every lane starts at origin; otherwise every lane's direction has the signs up (bit a
// set: component a positive) and none is zero.
struct PacketRay {
  int kx = 0, ky = 1, kz = 2;
  bool shared = true;
  int up = 0;
  float origin[3] = {0, 0, 0};
  Lanes org[3];      // each lane's origin by axis
  Lanes ox, oy, oz;  // ... and in the permuted axes
  Lanes sx, sy, sz;
  Lanes dir[3];
  // Lane l's prepared ray, for the scalar tests
  WatertightRay Lane(int l) const {
    WatertightRay w;
    w.kx = kx;
    w.ky = ky;
    w.kz = kz;
    w.ox = ox[l];
    w.oy = oy[l];
    w.oz = oz[l];
    w.sx = sx[l];
    w.sy = sy[l];
    w.sz = sz[l];
    w.valid = true;
    return w;
  }
};

// Prepares the rays of the lanes named by lanes (others take the first one's values); false where
// a direction is zero or not finite, the axis permutations differ, or the origins differ and the
// directions' signs do not agree (or an origin is not finite). Each lane's prepared ray is
// MakeWatertightRay's: the same permutation (the largest axis and its sign) and the same divisions.
SHEER_INLINE bool MakePacketRay(const Ray* rays, int lanes, PacketRay* ray) {
  const Ray& r0 = rays[__builtin_ctz(unsigned(lanes))];
  int kz = MaxAxis(Abs(r0.d));
  bool down = r0.d[kz] < 0, shared = true;
  alignas(kLaneAlign) float o[3][kLanes], d[3][kLanes];
  for (int l = 0; l < kLanes; ++l) {
    const Ray& r = lanes & (1 << l) ? rays[l] : r0;
    if (!IsFinite(r.d)) return false;
    Vec3 ad = Abs(r.d);
    if (MaxAxis(ad) != kz || ad[kz] == 0 || (r.d[kz] < 0) != down) return false;
    shared = shared && r.o == r0.o;
    for (int a = 0; a < 3; ++a) {
      o[a][l] = r.o[a];
      d[a][l] = r.d[a];
    }
  }
  int up = DirectionSigns(r0.d);
  for (int l = 0; l < kLanes && !shared; ++l) {
    const Ray& r = lanes & (1 << l) ? rays[l] : r0;
    if (up < 0 || DirectionSigns(r.d) != up || !IsFinite(r.o)) return false;
  }
  WatertightRay w = MakeWatertightRay(r0);
  ray->kx = w.kx;
  ray->ky = w.ky;
  ray->kz = w.kz;
  ray->shared = shared;
  ray->up = up;
  for (int a = 0; a < 3; ++a) {
    ray->origin[a] = r0.o[a];
    ray->org[a] = VLoad(o[a]);
    ray->dir[a] = VLoad(d[a]);
  }
  ray->ox = ray->org[w.kx];
  ray->oy = ray->org[w.ky];
  ray->oz = ray->org[w.kz];
  ray->sx = VDiv(ray->dir[w.kx], ray->dir[w.kz]);
  ray->sy = VDiv(ray->dir[w.ky], ray->dir[w.kz]);
  ray->sz = VDiv(VSet1(1.0f), ray->dir[w.kz]);
  return true;
}

// One triangle's line test (LineCrossesTriangle) on every lane at once: crossing names the lanes
// whose line crosses it with their t and barycentric weights; on_edge the lanes where an edge
// function is exactly 0, which the scalar test (its double-precision recheck) decides.
struct LaneCrossings {
  int crossing, on_edge;
  Lanes t, b1, b2;
};

SHEER_INLINE LaneCrossings CrossLanes(const PacketRay& ray, const LeafTriangle& tri, int lanes) {
  const float* a = tri.v;
  const float* b = tri.v + 3;
  const float* c = tri.v + 6;
  // Vertices relative to each lane's origin (one subtraction for all lanes where they share it),
  // permuted and sheared into each lane's ray space
  Lanes az4, bz4, cz4, ax, ay, bx, by, cx, cy;
  if (ray.shared) {
    const float* o = ray.origin;
    az4 = VSet1(a[ray.kz] - o[ray.kz]), bz4 = VSet1(b[ray.kz] - o[ray.kz]), cz4 = VSet1(c[ray.kz] - o[ray.kz]);
    ax = VSet1(a[ray.kx] - o[ray.kx]), ay = VSet1(a[ray.ky] - o[ray.ky]);
    bx = VSet1(b[ray.kx] - o[ray.kx]), by = VSet1(b[ray.ky] - o[ray.ky]);
    cx = VSet1(c[ray.kx] - o[ray.kx]), cy = VSet1(c[ray.ky] - o[ray.ky]);
  } else {
    az4 = VSub(VSet1(a[ray.kz]), ray.oz), bz4 = VSub(VSet1(b[ray.kz]), ray.oz), cz4 = VSub(VSet1(c[ray.kz]), ray.oz);
    ax = VSub(VSet1(a[ray.kx]), ray.ox), ay = VSub(VSet1(a[ray.ky]), ray.oy);
    bx = VSub(VSet1(b[ray.kx]), ray.ox), by = VSub(VSet1(b[ray.ky]), ray.oy);
    cx = VSub(VSet1(c[ray.kx]), ray.ox), cy = VSub(VSet1(c[ray.ky]), ray.oy);
  }
  ax = VSub(ax, VMul(ray.sx, az4));
  ay = VSub(ay, VMul(ray.sy, az4));
  bx = VSub(bx, VMul(ray.sx, bz4));
  by = VSub(by, VMul(ray.sy, bz4));
  cx = VSub(cx, VMul(ray.sx, cz4));
  cy = VSub(cy, VMul(ray.sy, cz4));
  // Scaled barycentric coordinates: mixed signs miss
  Lanes u = VSub(VMul(cx, by), VMul(cy, bx));
  Lanes v = VSub(VMul(ax, cy), VMul(ay, cx));
  Lanes w = VSub(VMul(bx, ay), VMul(by, ax));
  Lanes zero = VZero();
  Mask negative = Or(VLt(u, zero), VLt(v, zero), VLt(w, zero));
  Mask positive = Or(VGt(u, zero), VGt(v, zero), VGt(w, zero));
  LaneCrossings x{0, 0, VZero(), VZero(), VZero()};
  int unmixed = lanes & ~Bits(And(negative, positive));
  if (unmixed == 0) return x;
  x.on_edge = unmixed & Bits(Or(VEq(u, zero), VEq(v, zero), VEq(w, zero)));
  if ((unmixed & ~x.on_edge) == 0) return x;
  Lanes det = VAdd(VAdd(u, v), w);
  Lanes t_scaled = VAdd(VAdd(VMul(u, VMul(ray.sz, az4)), VMul(v, VMul(ray.sz, bz4))), VMul(w, VMul(ray.sz, cz4)));
  Lanes inv_det = VDiv(VSet1(1.0f), det);
  x.crossing = unmixed & ~x.on_edge & Bits(VNeq(det, zero));
  x.t = VMul(t_scaled, inv_det);
  x.b1 = VMul(v, inv_det);
  x.b2 = VMul(w, inv_det);
  return x;
}

// TraverseLeaves with lanes: the same node steps per lane, the children in the packet's order, a
// lane's far child pushed with its own interval. leaf(node, lanes, t0, t1) tests a leaf for its
// lanes and returns each lane's cutoff (TraverseLeaves' leaf value); a lane leaves the walk
// where its walk would stop (an entry that starts beyond its cutoff). From one origin
// (ray.shared) the children's order is the origin's side first; false where the origin lies on a
// split plane. Otherwise every lane crosses a plane the same way, toward the side its direction
// points to: the packet takes the child behind the plane first, and a lane whose origin lies
// beyond the plane only the other one (TraverseLeaves' near child, as t_split <= 0 there).
template <bool kShared, class Leaf>
SHEER_INLINE bool WalkPacket(const KdTreeView& tree, const PacketRay& ray, int lanes, Lanes t0, Lanes t1, Leaf& leaf) {
  struct Entry {
    uint32_t node;
    int lanes;
    Lanes t0, t1;
  };
  Entry stack[kTraversalStackSize];
  int sp = 0;
  uint32_t node = 0;
  int alive = lanes;
  const Lanes zero = VZero(), wider = VSet1(1 + kIntervalSlack), narrower = VSet1(1 - kIntervalSlack);
  for (;;) {
    KdNode n = tree.nodes[node];
    if (!n.IsLeaf()) {
      int a = n.Axis();
      float split = n.Split();
      uint32_t left = node + 1, right = n.RightChild();
      uint32_t near_child, far_child;
      int near_side;  // the lanes whose origin lies on near_child's side
      Lanes t_split;
      if constexpr (kShared) {
        float o = ray.origin[a];
        if (o == split) return false;  // the order of the children would depend on the direction
        near_child = o < split ? left : right;
        far_child = o < split ? right : left;
        near_side = lanes;
        t_split = VDiv(VSet1(split - o), ray.dir[a]);
      } else {
        bool up = ray.up >> a & 1;
        near_child = up ? left : right;
        far_child = up ? right : left;
        Lanes o = ray.org[a], s = VSet1(split);
        near_side = lanes & Bits(up ? VLt(o, s) : VLt(s, o));
        t_split = VDiv(VSub(s, o), ray.dir[a]);
      }
      // TraverseLeaves' cases per lane: the near child only (a direction parallel to the plane
      // too), the far child only, or both, the far child from the crossing on
      Lanes d = ray.dir[a];
      Mask near_only = Or(VLe(t_split, zero), VGt(t_split, VMul(t1, wider)));
      Mask far_only = AndNot(near_only, VLt(t_split, VMul(t0, narrower)));
      int far_lanes = (near_side & Bits(far_only)) | (lanes & ~near_side);
      int both = near_side & ~Bits(Or(near_only, far_only, VEq(d, zero)));
      int near_lanes = lanes & ~far_lanes;
      if (near_lanes == 0 || (far_lanes | both) == 0) {  // one child for every lane, intervals as they are
        node = near_lanes == 0 ? far_child : near_child;
        continue;
      }
      Mask both_mask = MaskOf(both);
      Lanes clipped = Select(VGt(t_split, t1), t1, t_split);
      Lanes far_t0 = Select(VLt(t_split, t0), t0, clipped);
      stack[sp++] = {far_child, far_lanes | both, Select(both_mask, far_t0, t0), t1};
      t1 = Select(both_mask, clipped, t1);
      node = near_child;
      lanes = near_lanes;
      continue;
    }
    // Next entry front to back; a lane whose entry starts beyond its cutoff is done
    Lanes cutoff = VMul(leaf(n, lanes, t0, t1), wider);
    for (;;) {
      if (sp == 0) return true;
      const Entry& e = stack[--sp];
      int pending = e.lanes & alive;
      int go = pending & Bits(VLe(e.t0, cutoff));
      alive &= ~(pending & ~go);
      if (go != 0) {
        node = e.node;
        lanes = go;
        t0 = e.t0;
        t1 = e.t1;
        break;
      }
    }
  }
}

// The packet's walk: from one origin, or from many.
template <class Leaf>
SHEER_INLINE bool Walk(const KdTreeView& tree, const PacketRay& ray, int lanes, Lanes t0, Lanes t1, Leaf& leaf) {
  return ray.shared ? WalkPacket<true>(tree, ray, lanes, t0, t1, leaf)
                    : WalkPacket<false>(tree, ray, lanes, t0, t1, leaf);
}

// The lanes that tested a triangle lately, a packet's Mailbox: per slot a triangle and the bits
// of the lanes that met it.
struct LaneMailbox {
  uint32_t tri[kMailboxSize];
  int lanes[kMailboxSize];
  LaneMailbox() {
    for (uint32_t i = 0; i < kMailboxSize; ++i) tri[i] = kNoTriangle;
  }
  int Of(uint32_t t) const { return tri[t % kMailboxSize] == t ? lanes[t % kMailboxSize] : 0; }
  void Add(uint32_t t, int bits) {
    uint32_t slot = t % kMailboxSize;
    lanes[slot] = (tri[slot] == t ? lanes[slot] : 0) | bits;
    tri[slot] = t;
  }
};

// The leaf step of TransmittancePacket: Transmittance's leaf step for each lane, every lane's line
// test of a triangle at once. Each lane keeps its product, its last crossing and whether it still
// sees light; its cutoff is its tmax, or -1 once a surface stopped it.
struct TransmittanceLanes {
  const PackedLeafTriangles& leaf_tris;
  const PacketRay& ray;
  const float* tmax;
  const LaneSurface* surfaces;
  uint32_t* occluder;
  Vec3 tr[kLanes];
  alignas(kLaneAlign) float last_t[kLanes] = {};
  int lit = 0;
  Lanes cutoff;        // tmax where lit, else -1
  LaneMailbox missed;  // as Transmittance's, lane by lane

  TransmittanceLanes(const PackedLeafTriangles& leaf_tris_, const PacketRay& ray_, const float* tmax_,
                     const LaneSurface* surfaces_, uint32_t* occluder_)
      : leaf_tris(leaf_tris_), ray(ray_), tmax(tmax_), surfaces(surfaces_), occluder(occluder_) {}

  // Multiplies lane l's crossing (from leaf reference ref) in; false once its product is 0
  bool Take(int l, const Hit& hit, uint32_t ref) {
    Vec3 f = surfaces[l](hit);
    tr[l] *= f;
    last_t[l] = hit.t;
    if (occluder && f.x == 0 && f.y == 0 && f.z == 0) *occluder = ref;
    return !(tr[l].x == 0 && tr[l].y == 0 && tr[l].z == 0);
  }

  SHEER_INLINE Lanes operator()(KdNode n, int lanes, Lanes, Lanes t1) {
    lanes &= lit;
    uint32_t first = n.TriangleOffset(), last = first + n.TriangleCount();
    if (first == last || lanes == 0) return cutoff;
    struct Crossing {
      float t, u, v;
      uint32_t tri, ref;
    } crossing[kLanes][kLeafCrossings];
    int crossings[kLanes] = {};
    Lanes end = VMin(VMul(t1, VSet1(1 + kIntervalSlack)), VLoadU(tmax));
    alignas(kLaneAlign) float leaf_end[kLanes];
    VStore(leaf_end, end);
    int overflow = 0, found = 0;
    for (uint32_t k = first; k < last; ++k) {
      const LeafTriangle& tri = leaf_tris[k];
      int test = lanes & ~overflow & ~missed.Of(tri.tri);
      if (test == 0) continue;
      LaneCrossings x = CrossLanes(ray, tri, test);
      // Lines that miss it or cross it behind the last crossing never count; crossings beyond the
      // leaf's end are a later leaf's
      int ahead = x.crossing & Bits(VGt(x.t, VLoad(last_t)));
      int missing = test & ~(ahead | x.on_edge);
      int inside = (ahead & Bits(VLt(x.t, end))) | x.on_edge;
      alignas(kLaneAlign) float t[kLanes], b1[kLanes], b2[kLanes];
      if (inside & ~x.on_edge) {
        VStore(t, x.t);
        VStore(b1, x.b1);
        VStore(b2, x.b2);
      }
      for (int rest = inside; rest != 0; rest &= rest - 1) {
        int l = __builtin_ctz(unsigned(rest));
        if (x.on_edge >> l & 1) {
          if (!LineCrossesTriangle(ray.Lane(l), tri, &t[l], &b1[l], &b2[l]) || !(t[l] > last_t[l])) {
            missing |= 1 << l;
            continue;
          }
          if (!(t[l] < leaf_end[l])) continue;
        }
        if (crossings[l] == kLeafCrossings) {
          overflow |= 1 << l;
          continue;
        }
        found |= 1 << l;
        int j = crossings[l]++;
        for (; j > 0 && crossing[l][j - 1].t > t[l]; --j) crossing[l][j] = crossing[l][j - 1];
        crossing[l][j] = {t[l], b1[l], b2[l], tri.tri, k};
      }
      if (missing != 0) missed.Add(tri.tri, missing);
    }
    int lit_before = lit;
    for (int rest = found | overflow; rest != 0; rest &= rest - 1) {
      int l = __builtin_ctz(unsigned(rest));
      if (!(overflow >> l & 1)) {
        for (int j = 0; j < crossings[l]; ++j) {
          const Crossing& c = crossing[l][j];
          if (c.t > last_t[l] && !Take(l, Hit{c.t, c.u, c.v, c.tri}, c.ref)) {
            lit &= ~(1 << l);
            break;
          }
        }
        continue;
      }
      // Many crossings in one leaf: take them nearest first, one pass each
      WatertightRay lane = ray.Lane(l);
      for (;;) {
        Hit hit;
        hit.t = leaf_end[l];
        uint32_t ref = kNoTriangle;
        for (uint32_t k = first; k < last; ++k) {
          const LeafTriangle& tri = leaf_tris[k];
          if (IntersectTriangle(lane, tri, last_t[l], &hit)) {
            hit.tri = tri.tri;
            ref = k;
          }
        }
        if (hit.tri == kNoTriangle) break;
        if (!Take(l, hit, ref)) {
          lit &= ~(1 << l);
          break;
        }
      }
    }
    if (lit != lit_before) cutoff = Select(MaskOf(lit), VLoadU(tmax), VSet1(-1.0f));
    return cutoff;
  }
};

bool Transmittance(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, const Ray* rays, const float* tmax,
                   int lanes, const LaneSurface* surfaces, uint32_t* occluder, Vec3* tr) {
  PacketRay ray;
  if (!MakePacketRay(rays, lanes, &ray)) return false;
  TransmittanceLanes leaf(leaf_tris, ray, tmax, surfaces, occluder);
  // Transmittance's start, lane by lane: the cached occluder, then the interval in the scene's box
  alignas(kLaneAlign) float t0[kLanes] = {}, t1[kLanes] = {};
  int walk = 0;
  for (int l = 0; l < kLanes; ++l) {
    if (!(lanes >> l & 1)) continue;
    leaf.tr[l] = Vec3(1.0f);
    if (occluder && *occluder != kNoTriangle &&
        CrossesOpaque(ray.Lane(l), leaf_tris[*occluder], tmax[l], surfaces[l])) {
      leaf.tr[l] = Vec3(0.0f);
      continue;
    }
    t1[l] = tmax[l];
    if (tree.node_count > 0 && !tree.bounds.Empty() && RayBoxInterval(rays[l], tree.bounds, &t0[l], &t1[l]))
      walk |= 1 << l;
  }
  leaf.lit = walk;
  leaf.cutoff = VLoadU(tmax);
  if (walk != 0 && !Walk(tree, ray, walk, VLoad(t0), VLoad(t1), leaf)) return false;
  for (int l = 0; l < kLanes; ++l) {
    if (!(lanes >> l & 1)) continue;
    Vec3 v = leaf.tr[l];
    tr[l] = v.x == 0 && v.y == 0 && v.z == 0 ? Vec3(0.0f) : v;
  }
  return true;
}

// The closest hits so far, lane by lane.
struct PacketHits {
  Lanes t, u, v, tri;  // tri: the triangle's index as bits
};

// One triangle for `lanes`: IntersectTriangle's acceptance (t in (0, closest)) of each lane's
// line test.
SHEER_INLINE void TestTriangle(const PacketRay& ray, const LeafTriangle& tri, int lanes, PacketHits* hits) {
  LaneCrossings x = CrossLanes(ray, tri, lanes);
  int take = x.crossing & Bits(And(VGt(x.t, VZero()), VLt(x.t, hits->t)));
  if (take != 0) {
    Mask m = MaskOf(take);
    hits->t = Select(m, x.t, hits->t);
    hits->u = Select(m, x.b1, hits->u);
    hits->v = Select(m, x.b2, hits->v);
    hits->tri = Select(m, VSplatBits(int32_t(tri.tri)), hits->tri);
  }
  if (x.on_edge != 0) {
    alignas(kLaneAlign) float t[kLanes], u1[kLanes], v1[kLanes];
    alignas(kLaneAlign) uint32_t id[kLanes];
    VStore(t, hits->t);
    VStore(u1, hits->u);
    VStore(v1, hits->v);
    VStore(reinterpret_cast<float*>(id), hits->tri);
    for (int l = 0; l < kLanes; ++l) {
      if (!(x.on_edge & (1 << l))) continue;
      Hit h{t[l], u1[l], v1[l], id[l]};
      if (IntersectTriangle(ray.Lane(l), tri, 0.0f, &h)) h.tri = tri.tri;
      t[l] = h.t;
      u1[l] = h.u;
      v1[l] = h.v;
      id[l] = h.tri;
    }
    hits->t = VLoad(t);
    hits->u = VLoad(u1);
    hits->v = VLoad(v1);
    hits->tri = VLoad(reinterpret_cast<const float*>(id));
  }
}

// The leaf step: each lane tests the leaf's triangles it has not tested lately (IntersectClosest's
// mailbox, one per lane: testing a triangle again never changes a lane's closest hit, so the
// mailbox only saves work); the cutoff is each lane's closest hit.
struct ClosestLanes {
  const PackedLeafTriangles& leaf_tris;
  const PacketRay& ray;
  PacketHits* hits;
  LaneMailbox tested;
  SHEER_INLINE Lanes operator()(KdNode n, int lanes, Lanes, Lanes) {
    uint32_t first = n.TriangleOffset(), last = first + n.TriangleCount();
    for (uint32_t k = first; k < last; ++k) {
      const LeafTriangle& tri = leaf_tris[k];
      int seen = tested.Of(tri.tri);
      tested.Add(tri.tri, lanes);
      if (lanes & ~seen) TestTriangle(ray, tri, lanes & ~seen, hits);
    }
    return hits->t;
  }
};

bool Closest(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, const Ray* rays, int lanes, Hit* hits) {
  PacketRay ray;
  if (!MakePacketRay(rays, lanes, &ray)) return false;
  // IntersectClosest's interval: (0, inf) within the scene's box
  alignas(kLaneAlign) float t0[kLanes], t1[kLanes];
  int walk = 0;
  for (int l = 0; l < kLanes; ++l) {
    t0[l] = 0;
    t1[l] = kInfinity;
    if ((lanes >> l & 1) && tree.node_count > 0 && !tree.bounds.Empty() &&
        RayBoxInterval(rays[l], tree.bounds, &t0[l], &t1[l]))
      walk |= 1 << l;
  }
  PacketHits h{VSet1(kInfinity), VZero(), VZero(), VSplatBits(int32_t(kNoTriangle))};
  ClosestLanes leaf{leaf_tris, ray, &h, {}};
  if (walk != 0 && !Walk(tree, ray, walk, VLoad(t0), VLoad(t1), leaf)) return false;
  alignas(kLaneAlign) float t[kLanes], u[kLanes], v[kLanes];
  alignas(kLaneAlign) uint32_t id[kLanes];
  VStore(t, h.t);
  VStore(u, h.u);
  VStore(v, h.v);
  VStore(reinterpret_cast<float*>(id), h.tri);
  for (int l = 0; l < kLanes; ++l)
    if (lanes >> l & 1) hits[l] = Hit{id[l] == kNoTriangle ? kInfinity : t[l], u[l], v[l], id[l]};
  return true;
}

}  // namespace lanes
}  // namespace sheer

#if SHEER_LANES == 8 || SHEER_LANES == 16
SHEER_TARGET_END()
#endif
