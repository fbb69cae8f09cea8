// Packets of rays walked together on the CPU in SIMD lanes: closest hits (the camera rays of a
// frame share the eye; the reflection and transmission rays of a level start at many points) and
// shadow-ray transmittance (a light's shadow rays start at the light). Rays that share their
// origin order every interior node's children the same way: the origin's side first. Rays from
// many origins whose directions share the signs of their components cross every plane the same
// way: each lane takes the child behind the plane first, or only the other one where its origin
// lies beyond it. One front-to-back walk with a mask of lanes then visits each ray's leaves in the
// order and with the intervals its own walk (TraverseLeaves) gives, and tests each leaf's
// triangles for all its lanes at once with the same float operations as the watertight test: the
// answers are IntersectClosest's and Transmittance's, bit for bit (docs/kdtree.md, "Traversal").
// The walks are compiled for three widths (packet_lanes.h): sixteen lanes where the CPU has
// AVX-512, eight where it has AVX2, four (SSE2) otherwise, chosen at run time.
#pragma once

#include "kdtree/traverse.h"

namespace sheer {

// The most rays one packet call takes.
constexpr int kPacketRays = 16;

// The signs of a direction's components (bit a set: component a positive), or -1 where one is 0
// or not a number: rays from different origins walk together only with the same signs.
inline int DirectionSigns(const Vec3& d) {
  if (!(d.x != 0 && d.y != 0 && d.z != 0)) return -1;
  return int(d.x > 0) | int(d.y > 0) << 1 | int(d.z > 0) << 2;
}

// The widest walk this CPU runs: 16 (AVX-512), 8 (AVX2), 4 (SSE2), or 0 (none: every call answers no
// lane).
int PacketWidth();

// The closest hits with t in (0, inf) of the rays rays[l] of the lanes l named by the bits of
// lanes (l < kPacketRays), which share their origin or the signs of their directions' components,
// walked at most width lanes at a time (4, 8 or 16: the widest of those this CPU walks). Returns
// the lanes answered, hits[l] written for those; the caller traces the others one by one. A group
// of width lanes goes unanswered where it cannot be walked together: its origins differ and so do
// its directions' signs (or a component is 0, or an origin not finite), a direction is zero or not
// finite, its rays' watertight axis permutations differ, or a shared origin lies on a split plane
// the walk meets (there the children's order depends on the direction); and so does a group of
// one ray (it walks faster alone).
int IntersectClosestPacket(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, const Ray* rays, int lanes,
                           int width, Hit* hits);

// One lane's surface transmittance functor, called at each surface its ray crosses (the hit's t,
// barycentrics and triangle), as Transmittance's surface_transmittance.
struct LaneSurface {
  Vec3 (*transmittance)(const void* surface, const Hit& hit);
  const void* surface;
  Vec3 operator()(const Hit& hit) const { return transmittance(surface, hit); }
};

// Transmittance over (0, tmax[l]) of the rays rays[l] of the lanes named by lanes, which share
// their origin or their directions' signs: tr[l] is Transmittance(tree, leaf_tris, rays[l], tmax[l], surfaces[l],
// occluder), bit for bit, one shadow cache (occluder, or null) serving every lane. Returns the lanes answered, as
// IntersectClosestPacket.
int TransmittancePacket(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, const Ray* rays,
                        const float* tmax, int lanes, int width, const LaneSurface* surfaces, uint32_t* occluder,
                        Vec3* tr);

}  // namespace sheer
