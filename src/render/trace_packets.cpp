// The camera rays' trace on the CPU: packets of neighbouring rays from the eye (kdtree/packet.h).
#include "render/tracer_impl.h"

namespace sheer {

void TraceSharedOriginPackets(const KdTreeView& tree, const GatheredLeafTriangles& leaf_tris, uint32_t begin,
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
    if (count == kPacketRays && IntersectClosestPacket(tree, leaf_tris, rays, hits)) {
      for (int l = 0; l < kPacketRays; ++l) hit[r[l]] = hits[l];
      return;
    }
    // A short packet at the end, or one the walk cannot take together: one ray at a time
    for (int l = 0; l < count; ++l) {
      Hit h;
      IntersectClosest(tree, leaf_tris, rays[l], 0.0f, kInfinity, &h);
      hit[r[l]] = h;
    }
  });
}

}  // namespace sheer
