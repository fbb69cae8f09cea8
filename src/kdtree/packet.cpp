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

// Walks the lanes in groups of width lanes (halved until this CPU walks it) with walk(first,
// group lanes, width); a group of one lane is left to the caller. Returns the lanes answered.
template <class W>
int InGroups(int lanes, int width, W walk) {
  if (PacketWidth() == 0) return 0;
  while (width > 4 && width > PacketWidth()) width /= 2;
  if (width != 16 && width != 8) width = 4;
  int answered = 0;
  for (int first = 0; first < kPacketRays; first += width) {
    int group = lanes >> first & ((1 << width) - 1);
    if ((group & (group - 1)) != 0 && walk(first, group, width)) answered |= group << first;
  }
  return answered;
}

}  // namespace

int IntersectClosestPacket(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, const Ray* rays, int lanes,
                           int width, Hit* hits) {
  return InGroups(lanes, width, [&](int first, int group, int w) {
#if defined(SHEER_PACKETS_AVX)
    if (w == 16) return lanes16::Closest(tree, leaf_tris, rays + first, group, hits + first);
    if (w == 8) return lanes8::Closest(tree, leaf_tris, rays + first, group, hits + first);
#endif
#if defined(__SSE2__)
    return lanes4::Closest(tree, leaf_tris, rays + first, group, hits + first);
#else
    return false;
#endif
  });
}

int TransmittancePacket(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, const Ray* rays,
                        const float* tmax, int lanes, int width, const LaneSurface* surfaces, uint32_t* occluder,
                        Vec3* tr) {
  return InGroups(lanes, width, [&](int first, int group, int w) {
#if defined(SHEER_PACKETS_AVX)
    if (w == 16)
      return lanes16::Transmittance(tree, leaf_tris, rays + first, tmax + first, group, surfaces + first, occluder,
                                    tr + first);
    if (w == 8)
      return lanes8::Transmittance(tree, leaf_tris, rays + first, tmax + first, group, surfaces + first, occluder,
                                   tr + first);
#endif
#if defined(__SSE2__)
    return lanes4::Transmittance(tree, leaf_tris, rays + first, tmax + first, group, surfaces + first, occluder,
                                 tr + first);
#else
    return false;
#endif
  });
}

}  // namespace sheer
