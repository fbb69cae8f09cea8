// Closest hits of a packet of rays from one origin, walked together on the CPU (SSE2 lanes).
// Rays that share their origin (the camera rays of a frame share the eye) order every interior
// node's children the same way: the origin's side first. One front-to-back walk with a mask of
// lanes then visits each ray's leaves in the order and with the intervals its own walk
// (TraverseLeaves) gives, and tests each leaf's triangles for all its lanes at once with the
// same float operations as the watertight test: the hits are IntersectClosest's, bit for bit
// (docs/kdtree.md, "Traversal").
#pragma once

#include "kdtree/traverse.h"

namespace sheer {

constexpr int kPacketRays = 4;

// The closest hits with t in (0, inf) of rays[0 .. kPacketRays), which share their origin. False,
// with nothing written, where the packet cannot be walked together: the origins differ, a
// direction is zero or not finite, the rays' watertight axis permutations differ, or the origin
// lies on a split plane the walk meets (there the children's order depends on the direction).
// The caller then traces the rays one by one. Always false where the target has no SSE2.
bool IntersectClosestPacket(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, const Ray* rays, Hit* hits);

}  // namespace sheer
