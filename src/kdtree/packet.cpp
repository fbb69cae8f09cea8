// The closest-hit packet walk of packet.h: IntersectClosest's walk (traverse.h) with kPacketRays lanes.
#include "kdtree/packet.h"

namespace sheer {

#if defined(__SSE2__)
namespace {

using namespace packet;

// The closest hits so far, lane by lane.
struct PacketHits {
  Lanes t, u, v, tri;  // tri: the triangle's index as bits
};

// One triangle for `lanes`: IntersectTriangle's acceptance (t in (0, closest)) of each lane's
// line test.
SHEER_INLINE void TestTriangle(const PacketRay& ray, const LeafTriangle& tri, int lanes, PacketHits* hits) {
  LaneCrossings x = CrossLanes(ray, tri, lanes);
  int take = x.crossing & Bits(_mm_and_ps(_mm_cmpgt_ps(x.t, _mm_setzero_ps()), _mm_cmplt_ps(x.t, hits->t)));
  if (take != 0) {
    Lanes m = MaskOf(take);
    hits->t = Select(m, x.t, hits->t);
    hits->u = Select(m, x.b1, hits->u);
    hits->v = Select(m, x.b2, hits->v);
    hits->tri = Select(m, _mm_castsi128_ps(_mm_set1_epi32(int32_t(tri.tri))), hits->tri);
  }
  if (x.on_edge != 0) {
    alignas(16) float t[kPacketRays], u1[kPacketRays], v1[kPacketRays];
    alignas(16) uint32_t id[kPacketRays];
    _mm_store_ps(t, hits->t);
    _mm_store_ps(u1, hits->u);
    _mm_store_ps(v1, hits->v);
    _mm_store_ps(reinterpret_cast<float*>(id), hits->tri);
    for (int l = 0; l < kPacketRays; ++l) {
      if (!(x.on_edge & (1 << l))) continue;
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

}  // namespace

bool IntersectClosestPacket(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, const Ray* rays, Hit* hits) {
  constexpr int kAll = (1 << kPacketRays) - 1;
  PacketRay ray;
  if (!MakePacketRay(rays, kAll, &ray)) return false;
  // IntersectClosest's interval: (0, inf) within the scene's box
  alignas(16) float t0[kPacketRays], t1[kPacketRays];
  int lanes = 0;
  for (int l = 0; l < kPacketRays; ++l) {
    t0[l] = 0;
    t1[l] = kInfinity;
    if (tree.node_count > 0 && !tree.bounds.Empty() && RayBoxInterval(rays[l], tree.bounds, &t0[l], &t1[l]))
      lanes |= 1 << l;
  }
  PacketHits h{_mm_set1_ps(kInfinity), _mm_setzero_ps(), _mm_setzero_ps(),
               _mm_castsi128_ps(_mm_set1_epi32(int32_t(kNoTriangle)))};
  ClosestLanes leaf{leaf_tris, ray, &h, {}};
  if (lanes != 0 && !WalkPacket(tree, ray, lanes, _mm_load_ps(t0), _mm_load_ps(t1), leaf)) return false;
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
