// The CPU instantiation of the Zhou et al. 2008 builder.
#include "kdtree/zhou_impl.h"

namespace sheer {

template class ZhouBuilder<CpuBackend>;

namespace zhou {

bool ZhouLoopsInLanes() {
#if defined(__x86_64__) && defined(__GNUC__)
  static const bool lanes = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
                            __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512vpopcntdq");
  return lanes;
#else
  return false;
#endif
}

void SweepAxesCpu(const SweepNode& node, SweepBest* best, int* axis) {
#if defined(__x86_64__) && defined(__GNUC__)
  if (ZhouLoopsInLanes()) return SweepAxesAvx512(node, best, axis);
#endif
  SweepAxes(node, best, axis);
}

void TallyBinsCpu(const BinPlanes& p, const Aabb* boxes, uint32_t begin, uint32_t end, BinTally* t) {
#if defined(__x86_64__) && defined(__GNUC__)
  if (ZhouLoopsInLanes()) return TallyBinsAvx512(p, boxes, begin, end, t);
#endif
  TallyBins(p, boxes, begin, end, t);
}

SideCounts ClassifySidesCpu(const Aabb* boxes, uint32_t begin, uint32_t end, int axis, float split, uint8_t* side,
                            uint32_t* straddling) {
#if defined(__x86_64__) && defined(__GNUC__)
  if (ZhouLoopsInLanes()) return ClassifySidesAvx512(boxes, begin, end, axis, split, side, straddling);
#endif
  return ClassifySides(boxes, begin, end, axis, split, side, straddling);
}

int SortPlanesCpu(const Aabb* boxes, int n, int axis, float* pos, uint64_t* starts, uint64_t* ends) {
#if defined(__x86_64__) && defined(__GNUC__)
  if (ZhouLoopsInLanes()) return SortPlanesAvx512(boxes, n, axis, pos, starts, ends);
#endif
  return SortPlanes(boxes, n, axis, pos, starts, ends);
}

}  // namespace zhou

#if !SHEER_HAS_CUDA
void BuildZhouOnCuda(const Triangles&, int, bool, KdTree<CpuBackend>*, std::vector<double>*) {
  throw Error("this build has no CUDA backend");
}
#endif

}  // namespace sheer
