// The tracer's kernels, written once for every backend; tracer.cpp and render.cu instantiate them.
#pragma once

#include <thrust/copy.h>

#include <algorithm>
#include <chrono>
#include <type_traits>

#include "base/compact.h"
#include "bsdf/bsdf.h"
#include "render/tracer.h"

namespace sheer {

// A hit turned into a shading point: position, geometric normal (for ray offsets) and the
// shading frame of the interpolated vertex normal. The geometric normal is turned to the side of
// the shading normal, so the frame's +z side is the side the surface's normals name (the outside
// of glass); two-sided materials handle wo.z < 0 inside the BSDF.
struct SurfacePoint {
  Vec3 p;
  Vec3 ng;
  Frame frame;
  uint32_t material = 0;
};

// The unit normal of a triangle's plane (+z for a degenerate triangle).
SHEER_CPU_GPU inline Vec3 GeometricNormal(const TriangleView& tris, uint32_t i) {
  Vec3 ng = Cross(tris.p1[i] - tris.p0[i], tris.p2[i] - tris.p0[i]);
  float ng_length = Length(ng);
  return ng_length > 0 ? ng / ng_length : Vec3(0, 0, 1);
}

// The interpolated vertex normal at a hit, unit length; ng where it is zero or not finite.
SHEER_CPU_GPU inline Vec3 ShadingNormal(const TriangleView& tris, const Hit& hit, Vec3 ng) {
  uint32_t i = hit.tri;
  float w = 1 - hit.u - hit.v;
  Vec3 ns = tris.n0[i] * w + tris.n1[i] * hit.u + tris.n2[i] * hit.v;
  float ns_length = Length(ns);
  return ns_length > 0 && IsFinite(ns_length) ? ns / ns_length : ng;
}

SHEER_CPU_GPU inline SurfacePoint MakeSurfacePoint(const TriangleView& tris, const Hit& hit) {
  uint32_t i = hit.tri;
  float w = 1 - hit.u - hit.v;
  SurfacePoint sp;
  sp.p = tris.p0[i] * w + tris.p1[i] * hit.u + tris.p2[i] * hit.v;
  Vec3 ng = GeometricNormal(tris, i);
  Vec3 ns = ShadingNormal(tris, hit, ng);
  sp.ng = Dot(ng, ns) < 0 ? -ng : ng;
  sp.frame = Frame::FromZ(ns);
  sp.material = tris.material[i];
  return sp;
}

// Background radiance of a ray that leaves the scene: a dark sky, brighter toward the horizon.
SHEER_CPU_GPU inline Vec3 Sky(const ShadingScene& scene, Vec3 d) {
  return Lerp(Clamp(d.y, 0.0f, 1.0f), scene.sky_horizon, scene.sky_zenith);
}

// What a shadow ray keeps crossing one surface: the material's transmittance along the ray,
// seen in the shading frame; nothing to compute for an opaque one. Small (the triangles by
// pointer): each shadow ray of a group gets one.
struct ShadowSurfaces {
  const TriangleView* triangles;
  const Material* materials;
  Vec3 dir;
  SHEER_CPU_GPU Vec3 operator()(const Hit& hit) const {
    const TriangleView& tris = *triangles;
    const Material& m = materials[tris.material[hit.tri]];
    if (!Transmits(m)) return Vec3(0.0f);
    Frame frame = Frame::FromZ(ShadingNormal(tris, hit, GeometricNormal(tris, hit.tri)));
    return ShadowTransmittance(m, frame.ToLocal(dir));
  }
};

// The shadow cache of a run of neighbouring shading points: per light (up to kShadowCacheLights),
// the leaf reference of the opaque triangle that stopped that light's last shadow ray, or
// kNoTriangle (Transmittance's occluder). Lights beyond the bound go without.
constexpr uint32_t kShadowCacheLights = 4;

struct ShadowCache {
  uint32_t occluder[kShadowCacheLights];
  SHEER_CPU_GPU ShadowCache() {
    for (uint32_t k = 0; k < kShadowCacheLights; ++k) occluder[k] = kNoTriangle;
  }
  SHEER_CPU_GPU uint32_t* Of(uint32_t light) { return light < kShadowCacheLights ? &occluder[light] : nullptr; }
};

// The transmittance of a light's shadow rays from up to G neighbouring hits (the lanes named
// by the bits of lanes): tr[l] = Transmittance(rays[l], tmax[l], surfaces[l]), one shadow cache
// (occluder, or null) for all, one walk per ray. On the CPU the rays of sixteen hits, which all
// start at the light, walk together in packets instead (ShadowPackets, trace_packets.cpp).
template <int G>
struct ShadowWalks {
  KdTreeView tree;
  PackedLeafTriangles leaf_tris;
  SHEER_CPU_GPU void operator()(const Ray* rays, const float* tmax, int lanes, const ShadowSurfaces* surfaces,
                                uint32_t* occluder, Vec3* tr) const {
    for (int l = 0; l < G; ++l)
      if (lanes >> l & 1) tr[l] = Transmittance(tree, leaf_tris, rays[l], tmax[l], surfaces[l], occluder);
  }
};

constexpr int kShadowPacketRays = 16;

struct ShadowPackets {
  KdTreeView tree;
  PackedLeafTriangles leaf_tris;
  void operator()(const Ray* rays, const float* tmax, int lanes, const ShadowSurfaces* surfaces, uint32_t* occluder,
                  Vec3* tr) const;
};

// Whitted local illumination of up to G neighbouring hits (hit[g] seen along d[g], g < count):
// emission, ambient, and every point light through the transmittance of the surfaces between
// (coloured, partial shadows), each light's shadow rays traced together by shadow. cache, where
// given, carries each light's last occluder from one shading point to the next.
template <int G, class S>
SHEER_CPU_GPU void ShadeGroup(const ShadingScene& scene, const TriangleView& tris, const S& shadow, const Vec3* d,
                              const Hit* hit, int count, ShadowCache* cache, Vec3* L) {
  SurfacePoint sp[G];
  OutgoingBsdf bsdf[G];
  int lit = 0;  // the hits a light can reach
  for (int g = 0; g < count; ++g) {
    if (hit[g].tri == kNoTriangle) {
      L[g] = Sky(scene, d[g]);
      continue;
    }
    const Material& m = scene.materials[tris.material[hit[g].tri]];
    L[g] = m.emission + AmbientReflectance(m) * scene.ambient;
    if (!HasNonDeltaLobes(m)) continue;  // no light reaches the eye through a delta lobe here
    sp[g] = MakeSurfacePoint(tris, hit[g]);
    bsdf[g] = MakeOutgoingBsdf(m, sp[g].frame.ToLocal(-d[g]));
    lit |= 1 << g;
  }
  for (uint32_t k = 0; lit != 0 && k < scene.light_count; ++k) {
    const PointLight& light = scene.lights[k];
    Ray rays[G];
    float tmax[G] = {}, dist2[G];
    ShadowSurfaces surfaces[G];
    Vec3 unshadowed[G], tr[G];
    int lanes = 0;
    for (int g = 0; g < count; ++g) {
      if (!(lit >> g & 1)) continue;
      Vec3 to_light = light.position - sp[g].p;
      dist2[g] = LengthSquared(to_light);
      if (!(dist2[g] > 0)) continue;
      Vec3 wi_world = to_light / sqrtf(dist2[g]);
      Vec3 wi = sp[g].frame.ToLocal(wi_world);
      Vec3 f = EvalBsdf(bsdf[g], wi);
      if (!(MaxComponent(f) > 0)) continue;
      // The shadow ray runs from the light to the offset point, so the rays of neighbouring
      // points share their origin
      Vec3 o = OffsetRayOrigin(sp[g].p, sp[g].ng, wi_world);
      rays[g] = Ray{light.position, -wi_world};
      tmax[g] = Length(light.position - o);
      surfaces[g] = ShadowSurfaces{&tris, scene.materials, wi_world};
      unshadowed[g] = f * fabsf(wi.z) * light.intensity;
      lanes |= 1 << g;
    }
    if (lanes == 0) continue;
    shadow(rays, tmax, lanes, surfaces, cache ? cache->Of(k) : nullptr, tr);
    for (int g = 0; g < count; ++g)
      if (lanes >> g & 1) L[g] += unshadowed[g] * tr[g] / dist2[g];
  }
}

// The order of a tile's camera rays: blocks of kCameraBlockSide x kCameraBlockSide pixels
// (narrower at the image's right edge), block by block across each band of kCameraBlockSide
// whole rows, so a run of kShadeRun neighbouring rays is a square of the image rather than a strip
// of one row. Inside a full block the rays go in Morton order (x and y bits interleaved): a
// packet's 16 rays are a 4 x 4 square, 4 rays a 2 x 2 one (docs/architecture.md, "Ray order").
// Pixels outside whole bands (at the ends of a tile that starts or stops mid-band) keep row
// order. Pixel(i) is the i-th ray's pixel; every pixel of [first, first + count) comes once.
constexpr uint32_t kCameraBlockSide = 8, kCameraBlockRays = kCameraBlockSide * kCameraBlockSide;
static_assert(kCameraBlockSide == 8, "CameraOrder decodes a block's Morton index of six bits");

struct CameraOrder {
  uint32_t first = 0, width = 1;
  uint32_t band_begin = 0, band_end = 0;  // pixels of the whole bands: [band_begin, band_end)
  SHEER_CPU_GPU uint32_t Pixel(uint32_t i) const {
    uint32_t p = first + i;
    if (p < band_begin || p >= band_end) return p;
    constexpr uint32_t side = kCameraBlockSide;
    uint32_t band = width * side, q = p - band_begin, k = q % band;
    uint32_t full = width / side * side;  // columns in full-width blocks
    uint32_t x, y;
    if (k < full * side) {
      uint32_t j = k % kCameraBlockRays;
      x = k / kCameraBlockRays * side + ((j & 1) | (j >> 1 & 2) | (j >> 2 & 4));
      y = (j >> 1 & 1) | (j >> 2 & 2) | (j >> 3 & 4);
    } else {  // the narrower blocks at the right edge
      uint32_t rest = width - full, j = k - full * side;
      x = full + j % rest;
      y = j / rest;
    }
    return band_begin + q / band * band + y * width + x;
  }
};

inline CameraOrder MakeCameraOrder(uint32_t width, uint32_t first, uint32_t count) {
  CameraOrder o;
  o.first = first;
  o.width = width;
  uint32_t band = width * kCameraBlockSide;
  o.band_begin = (first + band - 1) / band * band;
  o.band_end = (first + count) / band * band;
  if (o.band_end < o.band_begin) o.band_end = o.band_begin;
  return o;
}

// Step 1: one pinhole camera ray per pixel of the tile, in CameraOrder, path weight 1.
template <class B>
void GenerateCameraRays(const Camera& camera, int width, int height, uint32_t first_pixel, uint32_t count, Vec3* origin,
                        Vec3* direction, Vec3* weight, uint32_t* pixel) {
  Vec3 forward = Normalize(camera.target - camera.position);
  Vec3 right = Normalize(Cross(forward, camera.up));
  Vec3 up = Cross(right, forward);
  float tan_half = tanf(0.5f * camera.fov_y * kPi / 180.0f);
  float aspect = float(width) / float(height);
  Vec3 eye = camera.position;
  CameraOrder order = MakeCameraOrder(uint32_t(width), first_pixel, count);
  ParallelFor<B>("tracer.camera_rays", count, [=] SHEER_CPU_GPU(int64_t i) {
    uint32_t p = order.Pixel(uint32_t(i));
    float sx = (2 * (float(p % uint32_t(width)) + 0.5f) / float(width) - 1) * aspect * tan_half;
    float sy = (1 - 2 * (float(p / uint32_t(width)) + 0.5f) / float(height)) * tan_half;
    origin[i] = eye;
    direction[i] = Normalize(forward + right * sx + up * sy);
    weight[i] = Vec3(1.0f);
    pixel[i] = p;
  });
}

// Rays in an order that spreads each CPU worker's chunk over the whole image (the first chunks of
// the guided schedule hold half and a quarter of the rays), so costly regions (the curtain, the
// window) are shared between the threads: blocks of kScatterBlock neighbouring rays (kept
// together, so one worker walks neighbouring nodes and leaves while they are in its caches:
// blocks of 64 rays traced 2.5 ms and shaded 3 ms slower, docs/architecture.md), the blocks
// visited with a stride coprime to their count. RayScatter maps an index in
// [0, blocks * kScatterBlock) to a ray, or to n (none).
constexpr uint32_t kScatterBlock = 1024;

struct RayScatter {
  uint32_t n = 0, blocks = 0;
  uint64_t stride = 1;
  int64_t Size() const { return int64_t(blocks) * kScatterBlock; }
  SHEER_CPU_GPU uint32_t operator()(int64_t i) const {
    uint64_t block = uint64_t(i / kScatterBlock) * stride % blocks;
    uint64_t r = block * kScatterBlock + uint64_t(i % kScatterBlock);
    return r < n ? uint32_t(r) : n;
  }
};

inline RayScatter MakeRayScatter(uint32_t n) {
  RayScatter s;
  s.n = n;
  s.blocks = (n + kScatterBlock - 1) / kScatterBlock;
  s.stride = std::max<uint64_t>(1, uint64_t(0.6180339887 * s.blocks));
  auto gcd = [](uint64_t a, uint64_t b) {
    while (b != 0) {
      uint64_t r = a % b;
      a = b;
      b = r;
    }
    return a;
  };
  while (s.blocks > 1 && gcd(s.stride, s.blocks) != 1) ++s.stride;
  return s;
}

// Step 2 for rays that share their origin, on the CPU: packets of kPacketRays neighbouring rays
// walked together (kdtree/packet.h), the same hits as one by one (trace_packets.cpp).
void TraceSharedOriginPackets(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, uint32_t begin,
                              uint32_t end, const Vec3* origin, const Vec3* direction, Hit* hit);

// Step 2 for the spawned rays (many origins), on the CPU: neighbouring rays whose directions share
// their signs in packets (kdtree/packet.h), the same hits as one by one (trace_packets.cpp).
void TraceSpawnedPackets(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, uint32_t begin, uint32_t end,
                         const Vec3* origin, const Vec3* direction, Hit* hit);

// Step 2: the closest hit of every ray of a level, in packets on the CPU (the camera rays,
// shared_origin, from the eye; the spawned rays from many origins); on CUDA each thread walks one
// ray.
template <class B>
void TraceLevel(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, uint32_t begin, uint32_t end,
                const Vec3* origin, const Vec3* direction, Hit* hit, bool shared_origin) {
  if constexpr (B::kKind == BackendKind::kCpu) {
    if (shared_origin)
      TraceSharedOriginPackets(tree, leaf_tris, begin, end, origin, direction, hit);
    else
      TraceSpawnedPackets(tree, leaf_tris, begin, end, origin, direction, hit);
  } else {
    (void)shared_origin;
    ParallelFor<B>("tracer.trace", end - begin, [=] SHEER_CPU_GPU(int64_t i) {
      uint32_t r = begin + uint32_t(i);
      Hit h;
      IntersectClosest(tree, leaf_tris, Ray{origin[r], direction[r]}, 0.0f, kInfinity, &h);
      hit[r] = h;
    });
  }
}

// TraceDistances on the CPU: a captured frame's rays in packets of neighbours, as the tracer walks
// them (trace_packets.cpp).
void TraceDistancesInPackets(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, uint32_t count,
                             const Vec3* origin, const Vec3* direction, const float* tmax, float* t);

// Closest-hit distances of a batch of rays (kInfinity for a miss), one ray per thread (CUDA).
template <class B>
void TraceDistances(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, uint32_t count, const Vec3* origin,
                    const Vec3* direction, const float* tmax, float* t) {
  ParallelFor<B>("tracer.trace_batch", count, [=] SHEER_CPU_GPU(int64_t i) {
    Hit h;
    bool hit = IntersectClosest(tree, leaf_tris, Ray{origin[i], direction[i]}, 0.0f, tmax[i], &h);
    t[i] = hit ? h.t : kInfinity;
  });
}

// The reflection (lobe 0) or transmission (lobe 1) ray a hit spawns (its weight: the lobes').
SHEER_CPU_GPU inline Ray LobeRay(const SurfacePoint& sp, const SpecularLobes& lobes, int lobe) {
  Vec3 dir = sp.frame.ToWorld(lobe == 0 ? lobes.reflect_dir : lobes.transmit_dir);
  return Ray{OffsetRayOrigin(sp.p, sp.ng, dir), dir};
}

// Steps 3 and 4: flags the reflection and transmission rays worth tracing, two candidates per ray,
// and keeps each kept candidate's ray and path weight for WriteSpawns.
template <class B>
void FlagSpawns(const ShadingScene& scene, const TriangleView& tris, uint32_t begin, uint32_t end,
                float min_path_weight, const Vec3* direction, const Vec3* weight, const Hit* hit, uint32_t* flags,
                Vec3* spawn_origin, Vec3* spawn_direction, Vec3* spawn_weight) {
  ParallelFor<B>("tracer.flag_spawns", end - begin, [=] SHEER_CPU_GPU(int64_t i) {
    uint32_t r = begin + uint32_t(i);
    // Neither candidate from a miss, nor from a material without delta lobes (weight 0)
    if (hit[r].tri == kNoTriangle || !HasSpecularLobes(scene.materials[tris.material[hit[r].tri]])) {
      flags[2 * i] = flags[2 * i + 1] = 0u;
      return;
    }
    // One surface point and one pair of specular lobes for both candidates
    SurfacePoint sp = MakeSurfacePoint(tris, hit[r]);
    SpecularLobes lobes = Specular(scene.materials[sp.material], sp.frame.ToLocal(-direction[r]));
    for (int lobe = 0; lobe < 2; ++lobe) {
      // A lobe too weak to carry (the woven cloth's reflection: none) gets no ray computed
      Vec3 path_weight = weight[r] * (lobe == 0 ? lobes.reflect_weight : lobes.transmit_weight);
      bool keep = MaxComponent(path_weight) >= min_path_weight;
      Ray ray;
      if (keep) {
        ray = LobeRay(sp, lobes, lobe);
        keep = IsFinite(ray.d);
      }
      flags[2 * i + lobe] = keep ? 1u : 0u;
      if (keep) {
        spawn_origin[2 * i + lobe] = ray.o;
        spawn_direction[2 * i + lobe] = ray.d;
        spawn_weight[2 * i + lobe] = path_weight;
      }
    }
  });
}

// Writes the compacted spawned rays as the next level, in parent order (each pixel's rays stay together).
template <class B>
void WriteSpawns(uint32_t begin, uint32_t next, uint32_t count, const uint32_t* candidate, const Vec3* spawn_origin,
                 const Vec3* spawn_direction, const Vec3* spawn_weight, Vec3* origin, Vec3* direction, Vec3* weight,
                 uint32_t* pixel) {
  ParallelFor<B>("tracer.write_spawns", count, [=] SHEER_CPU_GPU(int64_t j) {
    uint32_t c = candidate[j], r = next + uint32_t(j);
    origin[r] = spawn_origin[c];
    direction[r] = spawn_direction[c];
    weight[r] = spawn_weight[c];
    pixel[r] = pixel[begin + c / 2];
  });
}

// Rays one ShadeHits iteration shades in order, carrying one ShadowCache: one square of camera
// rays (or their spawn) on the CPU, whose workers each take many; one ray on CUDA, where a thread
// per run would leave most of the GPU idle (so no cache there: each thread's cache starts empty).
// Within a run, groups of kShadeGroup neighbouring rays are shaded together, their shadow rays
// in one packet a light on the CPU.
template <class B>
constexpr uint32_t kShadeRun = B::kKind == BackendKind::kCpu ? kCameraBlockRays : 1;
template <class B>
constexpr int kShadeGroup = B::kKind == BackendKind::kCpu ? kShadowPacketRays : 1;
template <class B>
using ShadowTracer = std::conditional_t<B::kKind == BackendKind::kCpu, ShadowPackets, ShadowWalks<1>>;

// Step 5: the radiance every ray of the tile brings back, times its path weight.
template <class B>
void ShadeHits(const ShadingScene& scene, const KdTreeView& tree, const TriangleView& tris,
               const PackedLeafTriangles& leaf_tris, bool shadow_cache, uint32_t count, const Vec3* direction,
               const Vec3* weight, const Hit* hit, Vec3* radiance) {
  RayScatter scatter = MakeRayScatter(count);
  constexpr uint32_t run = kShadeRun<B>;
  constexpr int group = kShadeGroup<B>;
  static_assert(kScatterBlock % run == 0 && run % group == 0, "a run stays within one block of neighbouring rays");
  ShadowTracer<B> shadow{tree, leaf_tris};
  ParallelFor<B>("tracer.shade", scatter.Size() / run, [=] SHEER_CPU_GPU(int64_t i) {
    ShadowCache cache;
    for (int64_t s = i * run; s < (i + 1) * run; s += group) {
      uint32_t r[group];
      Vec3 d[group], L[group];
      Hit h[group];
      int n = 0;
      for (; n < group && scatter(s + n) != count; ++n) {
        r[n] = scatter(s + n);
        d[n] = direction[r[n]];
        h[n] = hit[r[n]];
      }
      ShadeGroup<group>(scene, tris, shadow, d, h, n, shadow_cache ? &cache : nullptr, L);
      for (int g = 0; g < n; ++g) radiance[r[g]] = weight[r[g]] * L[g];
      if (n < group) return;
    }
  });
}

// Step 6 for a level above 0: its rays come in parent order, so each pixel's rays form one run,
// summed in order and added to the pixel by the block of kResolveBlock rays it starts in (a run
// may go on past the block's end; deterministic, no atomics).
constexpr uint32_t kResolveBlock = 64;

template <class B>
void ResolveLevel(uint32_t begin, uint32_t end, const uint32_t* pixel, const Vec3* radiance, Vec3* accum) {
  uint32_t blocks = (end - begin + kResolveBlock - 1) / kResolveBlock;
  ParallelFor<B>("tracer.resolve", blocks, [=] SHEER_CPU_GPU(int64_t b) {
    uint32_t r = begin + uint32_t(b) * kResolveBlock, block_end = r + kResolveBlock < end ? r + kResolveBlock : end;
    while (r < block_end && r > begin && pixel[r] == pixel[r - 1]) ++r;  // the block before's run
    while (r < block_end) {
      uint32_t p = pixel[r];
      Vec3 sum;
      for (; r < end && pixel[r] == p; ++r) sum += radiance[r];
      accum[p] += sum;
    }
  });
}

// Step 6 for the camera rays: one per pixel, each written to its pixel.
template <class B>
void ResolveCameraLevel(uint32_t count, const uint32_t* pixel, const Vec3* radiance, Vec3* accum) {
  ParallelFor<B>("tracer.resolve_camera", count, [=] SHEER_CPU_GPU(int64_t i) { accum[pixel[i]] = radiance[i]; });
}

// Scales by the exposure; a pixel that is not finite (a bug upstream) is counted and set to 0.
template <class B>
uint32_t Expose(uint32_t pixels, float exposure, Vec3* accum) {
  uint32_t nonfinite = CountIf<B>(pixels, [=] SHEER_CPU_GPU(int64_t i) { return !IsFinite(accum[i]); });
  ParallelFor<B>("tracer.exposure", pixels, [=] SHEER_CPU_GPU(int64_t i) {
    Vec3 v = accum[i] * exposure;
    accum[i] = IsFinite(v) ? Max(v, Vec3(0.0f)) : Vec3(0.0f);
  });
  return nonfinite;
}

template <class B>
void Tracer<B>::SetScene(const Scene& scene) {
  CopyIn(scene.materials, &materials_);
  CopyIn(scene.lights, &lights_);
  ambient_ = scene.ambient;
}

template <class B>
std::vector<RayBatch> Tracer<B>::CapturedRays() const {
  std::vector<RayBatch> batches;
  for (size_t level = 0; level + 1 < level_begin_.size(); ++level) {
    uint32_t begin = level_begin_[level], end = level_begin_[level + 1];
    RayBatch batch;
    batch.origin.resize(end - begin);
    batch.direction.resize(end - begin);
    batch.tmax.assign(end - begin, kInfinity);
    thrust::copy(origin_.begin() + begin, origin_.begin() + end, batch.origin.begin());
    thrust::copy(direction_.begin() + begin, direction_.begin() + end, batch.direction.begin());
    batches.push_back(std::move(batch));
  }
  return batches;
}

template <class B>
double Tracer<B>::TraceBatch(const KdTreeView& tree, const TriangleView& tris, const RayBatch& rays, HitDistances* t) {
  batch_origin_ = rays.origin;
  batch_direction_ = rays.direction;
  batch_tmax_ = rays.tmax;
  batch_t_.resize(rays.size());
  auto t0 = std::chrono::steady_clock::now();
  PackedLeafTriangles leaf_tris = PackLeafTriangles(tree, tris);
  if constexpr (B::kKind == BackendKind::kCpu)
    TraceDistancesInPackets(tree, leaf_tris, uint32_t(rays.size()), Data(batch_origin_), Data(batch_direction_),
                            Data(batch_tmax_), Data(batch_t_));
  else
    TraceDistances<B>(tree, leaf_tris, uint32_t(rays.size()), Data(batch_origin_), Data(batch_direction_),
                      Data(batch_tmax_), Data(batch_t_));
  double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  t->resize(rays.size());
  thrust::copy(batch_t_.begin(), batch_t_.end(), t->begin());
  return ms;
}

template <class B>
PackedLeafTriangles Tracer<B>::PackLeafTriangles(const KdTreeView& tree, const TriangleView& tris) {
  if (packed_tris_.size() < tris.count) packed_tris_.resize(tris.count);
  PackTriangles<B>(tris, Data(packed_tris_));
  return PackedLeafTriangles{tree.indices, Data(packed_tris_)};
}

template <class B>
void Tracer<B>::Grow(size_t rays) {
  if (rays <= origin_.size()) return;
  size_t n = std::max(rays, origin_.size() + origin_.size() / 2);
  origin_.resize(n);
  direction_.resize(n);
  weight_.resize(n);
  radiance_.resize(n);
  pixel_.resize(n);
  hit_.resize(n);
}

template <class B>
bool Tracer<B>::TraceTile(const KdTreeView& tree, const TriangleView& tris, const PackedLeafTriangles& leaf_tris,
                          const Camera& camera, const TracerSettings& settings, uint32_t first_pixel,
                          uint32_t pixel_count) {
  using Clock = std::chrono::steady_clock;
  auto ms = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  ShadingScene scene{Data(materials_), Data(lights_),       uint32_t(lights_.size()),
                     ambient_,         settings.sky_zenith, settings.sky_horizon};

  // Camera rays, then trace and spawn level by level
  auto t0 = Clock::now();
  Grow(pixel_count);
  GenerateCameraRays<B>(camera, settings.width, settings.height, first_pixel, pixel_count, Data(origin_),
                        Data(direction_), Data(weight_), Data(pixel_));
  level_begin_.assign({0u, pixel_count});
  for (int level = 0;; ++level) {
    uint32_t begin = level_begin_[level], end = level_begin_[level + 1];
    TraceLevel<B>(tree, leaf_tris, begin, end, Data(origin_), Data(direction_), Data(hit_), level == 0);
    if (level >= settings.trace_depth || end == begin) break;
    uint32_t candidates = 2 * (end - begin);
    if (spawn_flags_.size() < candidates) {
      spawn_flags_.resize(candidates);
      spawn_offsets_.resize(candidates + 1);
      spawn_index_.resize(candidates);
      spawn_origin_.resize(candidates);
      spawn_direction_.resize(candidates);
      spawn_weight_.resize(candidates);
    }
    FlagSpawns<B>(scene, tris, begin, end, settings.min_path_weight, Data(direction_), Data(weight_), Data(hit_),
                  Data(spawn_flags_), Data(spawn_origin_), Data(spawn_direction_), Data(spawn_weight_));
    uint32_t spawned = CompactIndices<B>(Data(spawn_flags_), candidates, Data(spawn_offsets_), Data(spawn_index_));
    if (spawned == 0) break;
    if (uint64_t(end) + spawned > settings.max_tile_rays && pixel_count > 1) {
      timings.trace_ms += ms(t0, Clock::now());  // the halves trace it again; this time was spent too
      return false;
    }
    Grow(size_t(end) + spawned);
    WriteSpawns<B>(begin, end, spawned, Data(spawn_index_), Data(spawn_origin_), Data(spawn_direction_),
                   Data(spawn_weight_), Data(origin_), Data(direction_), Data(weight_), Data(pixel_));
    level_begin_.push_back(end + spawned);
  }
  uint32_t total = level_begin_.back();
  timings.rays += total;
  auto t1 = Clock::now();

  // Shade every hit of every level
  ShadeHits<B>(scene, tree, tris, leaf_tris, settings.shadow_cache, total, Data(direction_), Data(weight_), Data(hit_),
               Data(radiance_));
  auto t2 = Clock::now();

  // Sum the levels into the pixels: level 0 has one ray per pixel
  Vec3* accum = Data(accum_);
  const Vec3* radiance = Data(radiance_);
  ResolveCameraLevel<B>(pixel_count, Data(pixel_), radiance, accum);
  for (size_t level = 1; level + 1 < level_begin_.size(); ++level)
    ResolveLevel<B>(level_begin_[level], level_begin_[level + 1], Data(pixel_), radiance, accum);
  auto t3 = Clock::now();

  timings.trace_ms += ms(t0, t1);
  timings.shade_ms += ms(t1, t2);
  timings.resolve_ms += ms(t2, t3);
  timings.tiles++;
  return true;
}

template <class B>
void Tracer<B>::Render(const KdTreeView& tree, const TriangleView& tris, const Camera& camera,
                       const TracerSettings& settings, Image* out) {
  timings = TracerTimings{};
  uint32_t pixels = uint32_t(settings.width) * uint32_t(settings.height);
  if (accum_.size() != pixels) accum_.resize(pixels);
  uint32_t tile = std::max(1u, settings.tile_pixels);
  auto t0 = std::chrono::steady_clock::now();
  PackedLeafTriangles leaf_tris = PackLeafTriangles(tree, tris);
  timings.trace_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  // Tiles in pixel order; one over its ray budget is traced again in halves (the image does not
  // depend on the tile size)
  for (uint32_t first = 0; first < pixels;) {
    uint32_t count = std::min(tile, pixels - first);
    if (TraceTile(tree, tris, leaf_tris, camera, settings, first, count))
      first += count;
    else
      tile = std::max(1u, count / 2);
  }

  // Exposure, then out to the host image (the PNG writer applies the sRGB clamp)
  t0 = std::chrono::steady_clock::now();
  timings.nonfinite_pixels = Expose<B>(pixels, settings.exposure, Data(accum_));
  if (out->width != settings.width || out->height != settings.height) *out = Image(settings.width, settings.height);
  thrust::copy(accum_.begin(), accum_.end(), out->pixels.begin());
  timings.resolve_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace sheer
