// The CPU's closest-hit and shadow queries in packets of neighbouring rays from one origin
// (kdtree/packet.h).
#include "kdtree/packet.h"
#include "render/tracer_impl.h"

namespace sheer {

namespace {

// The closest hits of up to kPacketRays rays with t in (0, tmax[l]) (tmax null: unbounded):
// the unbounded ones walked together where the packet walk takes them, the others one by one.
// The hits are the same either way.
void ClosestHits(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, const Ray* rays, const float* tmax,
                 int count, Hit* hits) {
  int unbounded = 0;
  for (int l = 0; l < count; ++l)
    if (!tmax || tmax[l] == kInfinity) unbounded |= 1 << l;
  int answered = IntersectClosestPacket(tree, leaf_tris, rays, unbounded, PacketWidth(), hits);
  for (int l = 0; l < count; ++l)
    if (!(answered >> l & 1)) IntersectClosest(tree, leaf_tris, rays[l], 0.0f, tmax ? tmax[l] : kInfinity, &hits[l]);
}

}  // namespace

void ShadowPackets::operator()(const Ray* rays, const float* tmax, int lanes, const ShadowSurfaces* surfaces,
                               uint32_t* occluder, Vec3* tr) const {
  static_assert(kShadowPacketRays == kPacketRays, "a group's shadow rays are one packet call");
  LaneSurface lane_surfaces[kPacketRays];
  for (int l = 0; l < kPacketRays; ++l)
    lane_surfaces[l] = {[](const void* s, const Hit& hit) { return (*static_cast<const ShadowSurfaces*>(s))(hit); },
                        &surfaces[l]};
  int answered = TransmittancePacket(tree, leaf_tris, rays, tmax, lanes, PacketWidth(), lane_surfaces, occluder, tr);
  ShadowWalks<kPacketRays>{tree, leaf_tris}(rays, tmax, lanes & ~answered, surfaces, occluder, tr);
}

void TraceSharedOriginPackets(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, uint32_t begin,
                              uint32_t end, const Vec3* origin, const Vec3* direction, Hit* hit) {
  // Packets of consecutive rays: a packet never straddles a scatter block, so its rays are
  // neighbours in the camera order (two rows of eight pixels of a square)
  static_assert(kScatterBlock % kPacketRays == 0, "a packet stays within one block of neighbouring rays");
  RayScatter scatter = MakeRayScatter(end - begin);
  ParallelFor<CpuBackend>("tracer.trace_packets", scatter.Size() / kPacketRays, [=](int64_t i) {
    Ray rays[kPacketRays];
    uint32_t r[kPacketRays];
    int count = 0;
    for (; count < kPacketRays; ++count) {
      uint32_t k = scatter(i * kPacketRays + count);
      if (k == scatter.n) break;
      r[count] = begin + k;
      rays[count] = Ray{origin[r[count]], direction[r[count]]};
    }
    Hit hits[kPacketRays];
    ClosestHits(tree, leaf_tris, rays, nullptr, count, hits);
    for (int l = 0; l < count; ++l) hit[r[l]] = hits[l];
  });
}

void TraceDistancesInPackets(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, uint32_t count,
                             const Vec3* origin, const Vec3* direction, const float* tmax, float* t) {
  ParallelFor<CpuBackend>("tracer.trace_batch", (int64_t(count) + kPacketRays - 1) / kPacketRays, [=](int64_t i) {
    uint32_t first = uint32_t(i) * kPacketRays;
    int n = int(std::min<uint32_t>(kPacketRays, count - first));
    Ray rays[kPacketRays];
    for (int l = 0; l < n; ++l) rays[l] = Ray{origin[first + l], direction[first + l]};
    Hit hits[kPacketRays];
    ClosestHits(tree, leaf_tris, rays, tmax + first, n, hits);
    for (int l = 0; l < n; ++l) t[first + l] = hits[l].tri != kNoTriangle ? hits[l].t : kInfinity;
  });
}

}  // namespace sheer
