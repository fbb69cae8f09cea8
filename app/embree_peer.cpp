#include "app/embree_peer.h"

#include <algorithm>
#include <chrono>

#include "base/error.h"
#include "base/parallel.h"

#if SHEER_HAS_EMBREE
#include <embree3/rtcore.h>
#endif

namespace sheer {

namespace {
double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

// f(i) for i in [0, n) on the CPU team, in chunks of `chunk` items handed out as threads come free.
template <class F>
void InChunks(int64_t n, int64_t chunk, F f) {
  ParallelFor<CpuBackend>("peer.trace", (n + chunk - 1) / chunk, [&](int64_t c) {
    for (int64_t i = c * chunk, end = std::min(n, i + chunk); i < end; ++i) f(i);
  });
}
}  // namespace

#if SHEER_HAS_EMBREE

struct EmbreePeer::State {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
};

bool EmbreePeer::Available() { return true; }

EmbreePeer::EmbreePeer() : state_(new State) {
  state_->device = rtcNewDevice(nullptr);
  if (!state_->device) throw Error("Embree: cannot create a device");
}

EmbreePeer::~EmbreePeer() {
  if (state_->scene) rtcReleaseScene(state_->scene);
  if (state_->device) rtcReleaseDevice(state_->device);
}

double EmbreePeer::Build(const std::vector<Vec3>& p0, const std::vector<Vec3>& p1, const std::vector<Vec3>& p2) {
  auto start = std::chrono::steady_clock::now();
  if (state_->scene) rtcReleaseScene(state_->scene);
  state_->scene = rtcNewScene(state_->device);
  RTCGeometry geometry = rtcNewGeometry(state_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  const size_t n = p0.size();
  auto* vertices = static_cast<float*>(
      rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * n));
  auto* indices = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), n));
  ParallelFor<CpuBackend>("peer.vertices", int64_t(n), [&](int64_t i) {
    const Vec3* corners[3] = {&p0[i], &p1[i], &p2[i]};
    for (int k = 0; k < 3; ++k) {
      vertices[9 * i + 3 * k + 0] = corners[k]->x;
      vertices[9 * i + 3 * k + 1] = corners[k]->y;
      vertices[9 * i + 3 * k + 2] = corners[k]->z;
      indices[3 * i + k] = unsigned(3 * i + k);
    }
  });
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(state_->scene, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(state_->scene);
  return MillisecondsSince(start);
}

double EmbreePeer::TraceSingle(const RayBatch& rays, HitDistances* t) {
  t->resize(rays.size());
  RTCScene scene = state_->scene;
  float* out = t->data();
  auto start = std::chrono::steady_clock::now();
  const int64_t count = int64_t(rays.size());
  InChunks(count, 1024, [&](int64_t i) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh;
    rh.ray.org_x = rays.origin[i].x;
    rh.ray.org_y = rays.origin[i].y;
    rh.ray.org_z = rays.origin[i].z;
    rh.ray.dir_x = rays.direction[i].x;
    rh.ray.dir_y = rays.direction[i].y;
    rh.ray.dir_z = rays.direction[i].z;
    rh.ray.tnear = 0;
    rh.ray.tfar = rays.tmax[i];
    rh.ray.mask = ~0u;
    rh.ray.flags = 0;
    rh.ray.time = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &context, &rh);
    out[i] = rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? kInfinity : rh.ray.tfar;
  });
  return MillisecondsSince(start);
}

double EmbreePeer::TracePackets(const RayBatch& rays, HitDistances* t) {
  t->resize(rays.size());
  RTCScene scene = state_->scene;
  float* out = t->data();
  const int64_t packets = int64_t((rays.size() + 7) / 8);
  auto start = std::chrono::steady_clock::now();
  InChunks(packets, 128, [&](int64_t p) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    alignas(32) RTCRayHit8 rh;
    alignas(32) int valid[8];
    for (int k = 0; k < 8; ++k) {
      size_t i = size_t(p) * 8 + size_t(k);
      valid[k] = i < rays.size() ? -1 : 0;
      if (!valid[k]) continue;
      rh.ray.org_x[k] = rays.origin[i].x;
      rh.ray.org_y[k] = rays.origin[i].y;
      rh.ray.org_z[k] = rays.origin[i].z;
      rh.ray.dir_x[k] = rays.direction[i].x;
      rh.ray.dir_y[k] = rays.direction[i].y;
      rh.ray.dir_z[k] = rays.direction[i].z;
      rh.ray.tnear[k] = 0;
      rh.ray.tfar[k] = rays.tmax[i];
      rh.ray.mask[k] = ~0u;
      rh.ray.flags[k] = 0;
      rh.ray.time[k] = 0;
      rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect8(valid, scene, &context, &rh);
    for (int k = 0; k < 8; ++k) {
      size_t i = size_t(p) * 8 + size_t(k);
      if (valid[k]) out[i] = rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID ? kInfinity : rh.ray.tfar[k];
    }
  });
  return MillisecondsSince(start);
}

#else

struct EmbreePeer::State {};
bool EmbreePeer::Available() { return false; }
EmbreePeer::EmbreePeer() { throw Error("this build has no Embree peer (install libembree-dev and rebuild)"); }
EmbreePeer::~EmbreePeer() = default;
double EmbreePeer::Build(const std::vector<Vec3>&, const std::vector<Vec3>&, const std::vector<Vec3>&) { return 0; }
double EmbreePeer::TraceSingle(const RayBatch&, HitDistances*) { return 0; }
double EmbreePeer::TracePackets(const RayBatch&, HitDistances*) { return 0; }

#endif

}  // namespace sheer
