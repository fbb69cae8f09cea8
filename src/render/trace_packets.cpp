// The CPU's closest-hit and shadow queries in packets of neighbouring rays from one origin
// (kdtree/packet.h).
#include "kdtree/packet.h"
#include "render/tracer_impl.h"

namespace sheer {

namespace {

// The closest hits of up to kPacketRays rays with t in (0, tmax[l]) (tmax null: unbounded):
// walked together where the packet walk takes them (a full, unbounded packet from one origin),
// else one by one. The hits are the same either way.
void ClosestHits(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, const Ray* rays, const float* tmax,
                 int count, Hit* hits) {
  bool unbounded = count == kPacketRays;
  for (int l = 0; tmax && l < count; ++l) unbounded = unbounded && tmax[l] == kInfinity;
  if (unbounded && IntersectClosestPacket(tree, leaf_tris, rays, hits)) return;
  for (int l = 0; l < count; ++l)
    IntersectClosest(tree, leaf_tris, rays[l], 0.0f, tmax ? tmax[l] : kInfinity, &hits[l]);
}

}  // namespace

void ShadowPackets::operator()(const Ray* rays, const float* tmax, int lanes, const ShadowSurfaces* surfaces,
                               uint32_t* occluder, Vec3* tr) const {
  static_assert(kShadowPacketRays == kPacketRays, "a group's shadow rays are one packet");
  // A lone ray walks faster by itself
  if ((lanes & (lanes - 1)) != 0 && TransmittancePacket(tree, leaf_tris, rays, tmax, lanes, surfaces, occluder, tr))
    return;
  ShadowWalks<kPacketRays>{tree, leaf_tris}(rays, tmax, lanes, surfaces, occluder, tr);
}

void TraceSharedOriginPackets(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, uint32_t begin,
                              uint32_t end, const Vec3* origin, const Vec3* direction, Hit* hit) {
  // Packets of consecutive rays: a packet never straddles a scatter block, so its rays are
  // neighbours in the camera order (a row of four pixels of a square)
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
