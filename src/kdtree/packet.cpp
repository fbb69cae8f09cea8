// The packet walk of packet.h: IntersectClosest's walk (traverse.h) with kPacketRays lanes.
#include "kdtree/packet.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace sheer {

#if defined(__SSE2__)
namespace {

static_assert(kPacketRays == 4, "one SSE register of lanes");

using Lanes = __m128;

// Lane masks as bits (bit l: lane l) and as all-ones lanes.
int Bits(Lanes m) { return _mm_movemask_ps(m); }

Lanes MaskOf(int bits) {
  alignas(16) static const int32_t kMasks[16][4] = {{0, 0, 0, 0},   {-1, 0, 0, 0},   {0, -1, 0, 0},   {-1, -1, 0, 0},
                                                    {0, 0, -1, 0},  {-1, 0, -1, 0},  {0, -1, -1, 0},  {-1, -1, -1, 0},
                                                    {0, 0, 0, -1},  {-1, 0, 0, -1},  {0, -1, 0, -1},  {-1, -1, 0, -1},
                                                    {0, 0, -1, -1}, {-1, 0, -1, -1}, {0, -1, -1, -1}, {-1, -1, -1, -1}};
  return _mm_load_ps(reinterpret_cast<const float*>(kMasks[bits]));
}

// mask ? a : b, lane by lane.
Lanes Select(Lanes mask, Lanes a, Lanes b) { return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b)); }

Lanes Or(Lanes a, Lanes b, Lanes c) { return _mm_or_ps(_mm_or_ps(a, b), c); }

// The packet prepared for the watertight test: one axis permutation and origin for all lanes,
// each lane's shear and direction, and each lane's own prepared ray for the scalar recheck.
struct PacketRay {
  int kx = 0, ky = 1, kz = 2;
  float ox = 0, oy = 0, oz = 0;
  float origin[3] = {0, 0, 0};
  Lanes sx, sy, sz;
  Lanes dir[3];
  WatertightRay lane[kPacketRays];
};

// The closest hits so far, lane by lane.
struct PacketHits {
  Lanes t, u, v, tri;  // tri: the triangle's index as bits
};

// One triangle for `lanes`: LineCrossesTriangle's operations on every lane at once, then
// IntersectTriangle's acceptance (t in (0, closest)). A lane where an edge function is exactly 0
// takes the scalar test, whose double-precision recheck decides.
SHEER_INLINE void TestTriangle(const PacketRay& ray, const LeafTriangle& tri, int lanes, PacketHits* hits) {
  const float* a = tri.v;
  const float* b = tri.v + 3;
  const float* c = tri.v + 6;
  // Vertices relative to the origin, permuted and sheared into each lane's ray space
  float az = a[ray.kz] - ray.oz, bz = b[ray.kz] - ray.oz, cz = c[ray.kz] - ray.oz;
  Lanes az4 = _mm_set1_ps(az), bz4 = _mm_set1_ps(bz), cz4 = _mm_set1_ps(cz);
  Lanes ax = _mm_sub_ps(_mm_set1_ps(a[ray.kx] - ray.ox), _mm_mul_ps(ray.sx, az4));
  Lanes ay = _mm_sub_ps(_mm_set1_ps(a[ray.ky] - ray.oy), _mm_mul_ps(ray.sy, az4));
  Lanes bx = _mm_sub_ps(_mm_set1_ps(b[ray.kx] - ray.ox), _mm_mul_ps(ray.sx, bz4));
  Lanes by = _mm_sub_ps(_mm_set1_ps(b[ray.ky] - ray.oy), _mm_mul_ps(ray.sy, bz4));
  Lanes cx = _mm_sub_ps(_mm_set1_ps(c[ray.kx] - ray.ox), _mm_mul_ps(ray.sx, cz4));
  Lanes cy = _mm_sub_ps(_mm_set1_ps(c[ray.ky] - ray.oy), _mm_mul_ps(ray.sy, cz4));
  // Scaled barycentric coordinates: mixed signs miss
  Lanes u = _mm_sub_ps(_mm_mul_ps(cx, by), _mm_mul_ps(cy, bx));
  Lanes v = _mm_sub_ps(_mm_mul_ps(ax, cy), _mm_mul_ps(ay, cx));
  Lanes w = _mm_sub_ps(_mm_mul_ps(bx, ay), _mm_mul_ps(by, ax));
  Lanes zero = _mm_setzero_ps();
  Lanes negative = Or(_mm_cmplt_ps(u, zero), _mm_cmplt_ps(v, zero), _mm_cmplt_ps(w, zero));
  Lanes positive = Or(_mm_cmpgt_ps(u, zero), _mm_cmpgt_ps(v, zero), _mm_cmpgt_ps(w, zero));
  int crossing = lanes & ~Bits(_mm_and_ps(negative, positive));
  if (crossing == 0) return;
  int on_edge = crossing & Bits(Or(_mm_cmpeq_ps(u, zero), _mm_cmpeq_ps(v, zero), _mm_cmpeq_ps(w, zero)));
  int plain = crossing & ~on_edge;
  if (plain != 0) {
    Lanes det = _mm_add_ps(_mm_add_ps(u, v), w);
    Lanes t_scaled =
        _mm_add_ps(_mm_add_ps(_mm_mul_ps(u, _mm_mul_ps(ray.sz, az4)), _mm_mul_ps(v, _mm_mul_ps(ray.sz, bz4))),
                   _mm_mul_ps(w, _mm_mul_ps(ray.sz, cz4)));
    Lanes inv_det = _mm_div_ps(_mm_set1_ps(1.0f), det);
    Lanes t = _mm_mul_ps(t_scaled, inv_det);
    Lanes accept = _mm_and_ps(_mm_and_ps(_mm_cmpneq_ps(det, zero), _mm_cmpgt_ps(t, zero)), _mm_cmplt_ps(t, hits->t));
    int take = plain & Bits(accept);
    if (take != 0) {
      Lanes m = MaskOf(take);
      hits->t = Select(m, t, hits->t);
      hits->u = Select(m, _mm_mul_ps(v, inv_det), hits->u);
      hits->v = Select(m, _mm_mul_ps(w, inv_det), hits->v);
      hits->tri = Select(m, _mm_castsi128_ps(_mm_set1_epi32(int32_t(tri.tri))), hits->tri);
    }
  }
  if (on_edge != 0) {
    alignas(16) float t[kPacketRays], u1[kPacketRays], v1[kPacketRays];
    alignas(16) uint32_t id[kPacketRays];
    _mm_store_ps(t, hits->t);
    _mm_store_ps(u1, hits->u);
    _mm_store_ps(v1, hits->v);
    _mm_store_ps(reinterpret_cast<float*>(id), hits->tri);
    for (int l = 0; l < kPacketRays; ++l) {
      if (!(on_edge & (1 << l))) continue;
      Hit h{t[l], u1[l], v1[l], id[l]};
      if (IntersectTriangle(ray.lane[l], tri, 0.0f, &h)) h.tri = tri.tri;
      t[l] = h.t;
      u1[l] = h.u;
      v1[l] = h.v;
      id[l] = h.tri;
    }
    hits->t = _mm_load_ps(t);
    hits->u = _mm_load_ps(u1);
    hits->v = _mm_load_ps(v1);
    hits->tri = _mm_load_ps(reinterpret_cast<const float*>(id));
  }
}

// TraverseLeaves with lanes: the same node steps per lane, the children in the shared order,
// a lane's far child pushed with its own interval. A lane leaves the walk where its walk would
// stop (an entry that starts beyond its closest hit). False where the origin lies on a split.
bool WalkPacket(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, const PacketRay& ray, int lanes, Lanes t0,
                Lanes t1, PacketHits* hits) {
  struct Entry {
    uint32_t node;
    int lanes;
    Lanes t0, t1;
  };
  Entry stack[kTraversalStackSize];
  int sp = 0;
  uint32_t node = 0;
  int alive = lanes;
  // The lanes that tested a triangle lately (IntersectClosest's mailbox, one per lane): testing a
  // triangle again never changes a lane's closest hit, so the mailbox only saves work
  uint32_t mailbox_tri[kMailboxSize];
  int mailbox_lanes[kMailboxSize];
  for (uint32_t i = 0; i < kMailboxSize; ++i) mailbox_tri[i] = kNoTriangle;
  const Lanes zero = _mm_setzero_ps(), wider = _mm_set1_ps(1 + kIntervalSlack),
              narrower = _mm_set1_ps(1 - kIntervalSlack);
  for (;;) {
    KdNode n = tree.nodes[node];
    if (!n.IsLeaf()) {
      int a = n.Axis();
      float split = n.Split(), o = ray.origin[a];
      if (o == split) return false;  // the order of the children would depend on the direction
      uint32_t left = node + 1, right = n.RightChild();
      uint32_t near_child = o < split ? left : right, far_child = o < split ? right : left;
      // TraverseLeaves' cases per lane: the near child only (a direction parallel to the plane
      // too), the far child only, or both, the far child from the crossing on
      Lanes d = ray.dir[a];
      Lanes t_split = _mm_div_ps(_mm_set1_ps(split - o), d);
      Lanes near_only = _mm_or_ps(_mm_cmple_ps(t_split, zero), _mm_cmpgt_ps(t_split, _mm_mul_ps(t1, wider)));
      Lanes far_only = _mm_andnot_ps(near_only, _mm_cmplt_ps(t_split, _mm_mul_ps(t0, narrower)));
      int far_lanes = lanes & Bits(far_only);
      int both = lanes & ~Bits(Or(near_only, far_only, _mm_cmpeq_ps(d, zero)));
      int near_lanes = lanes & ~far_lanes;
      if (near_lanes == 0 || (far_lanes | both) == 0) {  // one child for every lane, intervals as they are
        node = near_lanes == 0 ? far_child : near_child;
        continue;
      }
      Lanes both_mask = MaskOf(both);
      Lanes clipped = Select(_mm_cmpgt_ps(t_split, t1), t1, t_split);
      Lanes far_t0 = Select(_mm_cmplt_ps(t_split, t0), t0, clipped);
      stack[sp++] = {far_child, far_lanes | both, Select(both_mask, far_t0, t0), t1};
      t1 = Select(both_mask, clipped, t1);
      node = near_child;
      lanes = near_lanes;
      continue;
    }
    uint32_t first = n.TriangleOffset(), last = first + n.TriangleCount();
    for (uint32_t k = first; k < last; ++k) {
      const LeafTriangle& tri = leaf_tris[k];
      uint32_t slot = tri.tri % kMailboxSize;
      int tested = mailbox_tri[slot] == tri.tri ? mailbox_lanes[slot] : 0;
      mailbox_tri[slot] = tri.tri;
      mailbox_lanes[slot] = tested | lanes;
      if (lanes & ~tested) TestTriangle(ray, tri, lanes & ~tested, hits);
    }
    // Next entry front to back; a lane whose entry starts beyond its closest hit is done
    Lanes cutoff = _mm_mul_ps(hits->t, wider);
    for (;;) {
      if (sp == 0) return true;
      const Entry& e = stack[--sp];
      int pending = e.lanes & alive;
      int go = pending & Bits(_mm_cmple_ps(e.t0, cutoff));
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

}  // namespace

bool IntersectClosestPacket(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, const Ray* rays, Hit* hits) {
  PacketRay ray;
  alignas(16) float sx[kPacketRays], sy[kPacketRays], sz[kPacketRays], d[3][kPacketRays];
  alignas(16) float t0[kPacketRays], t1[kPacketRays];
  int lanes = 0;
  for (int l = 0; l < kPacketRays; ++l) {
    const Ray& r = rays[l];
    if (!(r.o == rays[0].o) || !IsFinite(r.d)) return false;
    WatertightRay w = MakeWatertightRay(r);
    if (!w.valid) return false;
    if (l > 0 && (w.kx != ray.lane[0].kx || w.ky != ray.lane[0].ky || w.kz != ray.lane[0].kz)) return false;
    ray.lane[l] = w;
    sx[l] = w.sx;
    sy[l] = w.sy;
    sz[l] = w.sz;
    for (int a = 0; a < 3; ++a) d[a][l] = r.d[a];
    // IntersectClosest's interval: (0, inf) within the scene's box
    t0[l] = 0;
    t1[l] = kInfinity;
    if (tree.node_count > 0 && !tree.bounds.Empty() && RayBoxInterval(r, tree.bounds, &t0[l], &t1[l])) lanes |= 1 << l;
  }
  const WatertightRay& w = ray.lane[0];
  ray.kx = w.kx;
  ray.ky = w.ky;
  ray.kz = w.kz;
  ray.ox = w.ox;
  ray.oy = w.oy;
  ray.oz = w.oz;
  for (int a = 0; a < 3; ++a) {
    ray.origin[a] = rays[0].o[a];
    ray.dir[a] = _mm_load_ps(d[a]);
  }
  ray.sx = _mm_load_ps(sx);
  ray.sy = _mm_load_ps(sy);
  ray.sz = _mm_load_ps(sz);
  PacketHits h{_mm_set1_ps(kInfinity), _mm_setzero_ps(), _mm_setzero_ps(),
               _mm_castsi128_ps(_mm_set1_epi32(int32_t(kNoTriangle)))};
  if (lanes != 0 && !WalkPacket(tree, leaf_tris, ray, lanes, _mm_load_ps(t0), _mm_load_ps(t1), &h)) return false;
  alignas(16) float t[kPacketRays], u[kPacketRays], v[kPacketRays];
  alignas(16) uint32_t id[kPacketRays];
  _mm_store_ps(t, h.t);
  _mm_store_ps(u, h.u);
  _mm_store_ps(v, h.v);
  _mm_store_ps(reinterpret_cast<float*>(id), h.tri);
  for (int l = 0; l < kPacketRays; ++l) hits[l] = Hit{id[l] == kNoTriangle ? kInfinity : t[l], u[l], v[l], id[l]};
  return true;
}

#else

bool IntersectClosestPacket(const KdTreeView&, const PackedLeafTriangles&, const Ray*, Hit*) { return false; }

#endif

}  // namespace sheer
