// The CPU's closest-hit and shadow queries in packets of neighbouring rays (kdtree/packet.h): from
// one origin (the camera rays, the shadow rays from a light) or from many (the spawned rays).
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

// ClosestHits of the rays packet[0, n) of the arrays (tmax null: unbounded), hits[l] for packet[l].
void ClosestHitsOf(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, const Vec3* origin,
                   const Vec3* direction, const float* tmax, const uint32_t* packet, int n, Hit* hits) {
  Ray rays[kPacketRays];
  float bound[kPacketRays];
  for (int l = 0; l < n; ++l) {
    rays[l] = Ray{origin[packet[l]], direction[packet[l]]};
    if (tmax) bound[l] = tmax[packet[l]];
  }
  ClosestHits(tree, leaf_tris, rays, tmax ? bound : nullptr, n, hits);
}

// The rays begin + k of scatter indices [i width, (i + 1) width) into r, up to the first index
// past the rays; returns how many.
uint32_t ScatteredRun(const RayScatter& scatter, uint32_t begin, int64_t i, uint32_t width, uint32_t* r) {
  uint32_t count = 0;
  for (; count < width; ++count) {
    uint32_t k = scatter(i * width + count);
    if (k == scatter.n) break;
    r[count] = begin + k;
  }
  return count;
}

// The rays of a window of neighbouring rays a packet walk takes together: up to kSpawnWindow.
constexpr uint32_t kSpawnWindow = 256;

// The rays r[0, count) (count <= kSpawnWindow) sorted stably by the signs of their directions'
// components and their largest axis, so a packet's rays cross every plane the same way and share
// the watertight test's axis permutation, then handed on in runs of up to kPacketRays of one kind:
// packet(rays, n) with n of the sorted indices.
template <class F>
void InSignPackets(const Vec3* direction, const uint32_t* r, uint32_t count, F packet) {
  constexpr uint32_t kKinds = 9 * 3;  // signs (8: a component is 0) by largest axis
  uint8_t kind[kSpawnWindow];
  uint32_t start[kKinds + 1] = {};
  for (uint32_t j = 0; j < count; ++j) {
    Vec3 d = direction[r[j]];
    int signs = DirectionSigns(d);
    kind[j] = uint8_t((signs < 0 ? 8 : signs) * 3 + MaxAxis(Abs(d)));
    start[kind[j] + 1]++;
  }
  for (uint32_t k = 0; k < kKinds; ++k) start[k + 1] += start[k];
  uint32_t sorted[kSpawnWindow];
  for (uint32_t j = 0; j < count; ++j) sorted[start[kind[j]]++] = r[j];
  // start[k] is now the end of kind k's run
  for (uint32_t k = 0, first = 0; k < kKinds; first = start[k++])
    for (uint32_t p = first; p < start[k]; p += kPacketRays)
      packet(sorted + p, int(std::min<uint32_t>(kPacketRays, start[k] - p)));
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
  // neighbours in the camera order (a 4 x 4 square of pixels)
  static_assert(kScatterBlock % kPacketRays == 0, "a packet stays within one block of neighbouring rays");
  RayScatter scatter = MakeRayScatter(end - begin);
  ParallelFor<CpuBackend>("tracer.trace_packets", scatter.Size() / kPacketRays, [=](int64_t i) {
    uint32_t r[kPacketRays];
    int count = int(ScatteredRun(scatter, begin, i, kPacketRays, r));
    Hit hits[kPacketRays];
    ClosestHitsOf(tree, leaf_tris, origin, direction, nullptr, r, count, hits);
    for (int l = 0; l < count; ++l) hit[r[l]] = hits[l];
  });
}

void TraceSpawnedPackets(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, uint32_t begin, uint32_t end,
                         const Vec3* origin, const Vec3* direction, Hit* hit) {
  static_assert(kScatterBlock % kSpawnWindow == 0, "a window stays within one block of neighbouring rays");
  RayScatter scatter = MakeRayScatter(end - begin);
  ParallelFor<CpuBackend>("tracer.trace_spawned", scatter.Size() / kSpawnWindow, [=](int64_t i) {
    uint32_t r[kSpawnWindow];
    uint32_t count = ScatteredRun(scatter, begin, i, kSpawnWindow, r);
    InSignPackets(direction, r, count, [&](const uint32_t* packet, int n) {
      Hit hits[kPacketRays];
      ClosestHitsOf(tree, leaf_tris, origin, direction, nullptr, packet, n, hits);
      for (int l = 0; l < n; ++l) hit[packet[l]] = hits[l];
    });
  });
}

void TraceDistancesInPackets(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, uint32_t count,
                             const Vec3* origin, const Vec3* direction, const float* tmax, float* t) {
  // Windows of neighbouring rays as the tracer walks them: those from one origin (a level of camera
  // rays) in their order, the others as TraceSpawnedPackets sorts them
  ParallelFor<CpuBackend>("tracer.trace_batch", (int64_t(count) + kSpawnWindow - 1) / kSpawnWindow, [=](int64_t i) {
    uint32_t first = uint32_t(i) * kSpawnWindow, n = std::min<uint32_t>(kSpawnWindow, count - first);
    uint32_t r[kSpawnWindow];
    bool shared = true;
    for (uint32_t j = 0; j < n; ++j) {
      r[j] = first + j;
      shared = shared && origin[first + j] == origin[first];
    }
    auto walk = [&](const uint32_t* packet, int lanes) {
      Hit hits[kPacketRays];
      ClosestHitsOf(tree, leaf_tris, origin, direction, tmax, packet, lanes, hits);
      for (int l = 0; l < lanes; ++l) t[packet[l]] = hits[l].tri != kNoTriangle ? hits[l].t : kInfinity;
    };
    if (shared) {
      for (uint32_t j = 0; j < n; j += kPacketRays) walk(r + j, int(std::min<uint32_t>(kPacketRays, n - j)));
    } else {
      InSignPackets(direction, r, n, walk);
    }
  });
}

}  // namespace sheer
