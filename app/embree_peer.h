// Intel Embree as a peer for `sheer bench --peer embree`: the same triangles, rebuilt into its
// BVH every frame, and the same ray batches traced through it, timed side by side with ours.
#pragma once

#include <memory>
#include <vector>

#include "base/math.h"
#include "render/tracer.h"

namespace sheer {

// RayBatch and HitDistances: the tracer's (render/tracer.h).

class EmbreePeer {
 public:
  // False where this binary was built without Embree.
  static bool Available();

  EmbreePeer();
  ~EmbreePeer();
  // Builds the BVH over the triangles (p0, p1, p2 per triangle); returns milliseconds.
  double Build(const std::vector<Vec3>& p0, const std::vector<Vec3>& p1, const std::vector<Vec3>& p2);
  // Traces the rays one at a time (rtcIntersect1) on all threads; returns milliseconds.
  double TraceSingle(const RayBatch& rays, HitDistances* t);
  // Traces the rays in 8-wide packets (rtcIntersect8); returns milliseconds.
  double TracePackets(const RayBatch& rays, HitDistances* t);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace sheer
