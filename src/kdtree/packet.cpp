// The packet walks of packet.h: four lanes here (SSE2), eight in packet_avx2.cpp (AVX2), sixteen in
// packet_avx512.cpp (AVX-512), and the choice between them.
#include "kdtree/packet.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#define SHEER_LANES 4
#include "kdtree/packet_lanes.h"
#undef SHEER_LANES
#endif

namespace sheer {

#if defined(__SSE2__) && (defined(__x86_64__) || defined(__i386__)) && defined(__GNUC__)
#define SHEER_PACKETS_AVX 1
namespace lanes8 {
bool Closest(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, const Ray* rays, int lanes, Hit* hits);
bool Transmittance(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, const Ray* rays, const float* tmax,
                   int lanes, const LaneSurface* surfaces, uint32_t* occluder, Vec3* tr);
}  // namespace lanes8
namespace lanes16 {
bool Closest(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, const Ray* rays, int lanes, Hit* hits);
bool Transmittance(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, const Ray* rays, const float* tmax,
                   int lanes, const LaneSurface* surfaces, uint32_t* occluder, Vec3* tr);
}  // namespace lanes16
#endif

int PacketWidth() {
#if defined(SHEER_PACKETS_AVX)
  static const int width = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") ? 16
                           : __builtin_cpu_supports("avx2")                                        ? 8
                                                                                                   : 4;
  return width;
#elif defined(__SSE2__)
  return 4;
#else
  return 0;
#endif
}

namespace {

// One width's walks (packet_lanes.h).
struct Walks {
  int width;
  bool (*closest)(const KdTreeView&, const PackedLeafTriangles&, const Ray*, int, Hit*);
  bool (*transmittance)(const KdTreeView&, const PackedLeafTriangles&, const Ray*, const float*, int,
                        const LaneSurface*, uint32_t*, Vec3*);
};

// The widest walks of at most width lanes this CPU runs; null where there are none.
const Walks* WalksFor(int width) {
  static const Walks kWalks[] = {
#if defined(SHEER_PACKETS_AVX)
    {16, lanes16::Closest, lanes16::Transmittance},
    {8, lanes8::Closest, lanes8::Transmittance},
#endif
#if defined(__SSE2__)
    {4, lanes4::Closest, lanes4::Transmittance},
#endif
    {0, nullptr, nullptr}
  };
  for (const Walks& w : kWalks)
    if (w.width > 0 && w.width <= width && w.width <= PacketWidth()) return &w;
  return nullptr;
}

// Walks the lanes in groups with walk(walks, first lane, group lanes), the widest walks of at most
// width lanes; a group of one lane is left to the caller. Returns the lanes answered.
template <class W>
int InGroups(int lanes, int width, W walk) {
  const Walks* walks = WalksFor(width);
  if (!walks) return 0;
  int answered = 0;
  for (int first = 0; first < kPacketRays; first += walks->width) {
    int group = lanes >> first & ((1 << walks->width) - 1);
    if ((group & (group - 1)) != 0 && walk(*walks, first, group)) answered |= group << first;
  }
  return answered;
}

}  // namespace

int IntersectClosestPacket(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, const Ray* rays, int lanes,
                           int width, Hit* hits) {
  return InGroups(lanes, width, [&](const Walks& w, int first, int group) {
    return w.closest(tree, leaf_tris, rays + first, group, hits + first);
  });
}

int TransmittancePacket(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, const Ray* rays,
                        const float* tmax, int lanes, int width, const LaneSurface* surfaces, uint32_t* occluder,
                        Vec3* tr) {
  return InGroups(lanes, width, [&](const Walks& w, int first, int group) {
    return w.transmittance(tree, leaf_tris, rays + first, tmax + first, group, surfaces + first, occluder, tr + first);
  });
}

}  // namespace sheer
