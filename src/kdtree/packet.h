// Packets of rays from one origin, walked together on the CPU (SSE2 lanes): closest hits (the
// camera rays of a frame share the eye) and shadow-ray transmittance (a light's shadow rays
// start at the light). Rays that share their origin order every interior node's children the
// same way: the origin's side first. One front-to-back walk with a mask of lanes then visits each
// ray's leaves in the order and with the intervals its own walk (TraverseLeaves) gives, and tests
// each leaf's triangles for all its lanes at once with the same float operations as the
// watertight test: the answers are IntersectClosest's and Transmittance's, bit for bit
// (docs/kdtree.md, "Traversal").
#pragma once

#include "kdtree/traverse.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace sheer {

constexpr int kPacketRays = 4;

// The closest hits with t in (0, inf) of rays[0 .. kPacketRays), which share their origin. False,
// with nothing written, where the packet cannot be walked together: the origins differ, a
// direction is zero or not finite, the rays' watertight axis permutations differ, or the origin
// lies on a split plane the walk meets (there the children's order depends on the direction).
// The caller then traces the rays one by one. Always false where the target has no SSE2.
bool IntersectClosestPacket(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, const Ray* rays, Hit* hits);

// Transmittance over (0, tmax[l]) of the rays rays[l] of the lanes l named by the bits of lanes,
// which share their origin: tr[l] is Transmittance(tree, leaf_tris, rays[l], tmax[l],
// surfaces[l], occluder), bit for bit, one shadow cache (occluder, or null) serving every lane.
// False, with nothing written to tr, where IntersectClosestPacket would refuse the packet.
template <class F>
bool TransmittancePacket(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, const Ray* rays,
                         const float* tmax, int lanes, const F* surfaces, uint32_t* occluder, Vec3* tr);

#if defined(__SSE2__)
namespace packet {

static_assert(kPacketRays == 4, "one SSE register of lanes");

using Lanes = __m128;

// Lane masks as bits (bit l: lane l) and as all-ones lanes.
inline int Bits(Lanes m) { return _mm_movemask_ps(m); }

inline Lanes MaskOf(int bits) {
  alignas(16) static const int32_t kMasks[16][4] = {{0, 0, 0, 0},   {-1, 0, 0, 0},   {0, -1, 0, 0},   {-1, -1, 0, 0},
                                                    {0, 0, -1, 0},  {-1, 0, -1, 0},  {0, -1, -1, 0},  {-1, -1, -1, 0},
                                                    {0, 0, 0, -1},  {-1, 0, 0, -1},  {0, -1, 0, -1},  {-1, -1, 0, -1},
                                                    {0, 0, -1, -1}, {-1, 0, -1, -1}, {0, -1, -1, -1}, {-1, -1, -1, -1}};
  return _mm_load_ps(reinterpret_cast<const float*>(kMasks[bits]));
}

// mask ? a : b, lane by lane.
inline Lanes Select(Lanes mask, Lanes a, Lanes b) { return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b)); }

inline Lanes Or(Lanes a, Lanes b, Lanes c) { return _mm_or_ps(_mm_or_ps(a, b), c); }

// The packet prepared for the watertight test: one axis permutation and origin for all lanes,
// each lane's shear and direction, and each lane's own prepared ray for the scalar recheck.
struct PacketRay {
  int kx = 0, ky = 1, kz = 2;
  float ox = 0, oy = 0, oz = 0;
  float origin[3] = {0, 0, 0};
  Lanes sx, sy, sz;
  Lanes dir[3];
  WatertightRay lane[kPacketRays];
};

// Prepares the rays of the lanes named by lanes (others take the first one's values); false where
// their origins differ, a direction is zero or not finite, or their axis permutations differ.
inline bool MakePacketRay(const Ray* rays, int lanes, PacketRay* ray) {
  int first = __builtin_ctz(unsigned(lanes));
  alignas(16) float sx[kPacketRays], sy[kPacketRays], sz[kPacketRays], d[3][kPacketRays];
  for (int l = 0; l < kPacketRays; ++l) {
    const Ray& r = rays[lanes & (1 << l) ? l : first];
    if (!(r.o == rays[first].o) || !IsFinite(r.d)) return false;
    WatertightRay w = MakeWatertightRay(r);
    if (!w.valid) return false;
    if (l > 0 && (w.kx != ray->lane[0].kx || w.ky != ray->lane[0].ky || w.kz != ray->lane[0].kz)) return false;
    ray->lane[l] = w;
    sx[l] = w.sx;
    sy[l] = w.sy;
    sz[l] = w.sz;
    for (int a = 0; a < 3; ++a) d[a][l] = r.d[a];
  }
  const WatertightRay& w = ray->lane[0];
  ray->kx = w.kx;
  ray->ky = w.ky;
  ray->kz = w.kz;
  ray->ox = w.ox;
  ray->oy = w.oy;
  ray->oz = w.oz;
  for (int a = 0; a < 3; ++a) {
    ray->origin[a] = rays[first].o[a];
    ray->dir[a] = _mm_load_ps(d[a]);
  }
  ray->sx = _mm_load_ps(sx);
  ray->sy = _mm_load_ps(sy);
  ray->sz = _mm_load_ps(sz);
  return true;
}

// One triangle's line test (LineCrossesTriangle) on every lane at once: crossing names the lanes
// whose line crosses it with their t and barycentric weights; on_edge the lanes where an edge
// function is exactly 0, which the scalar test (its double-precision recheck) decides.
struct LaneCrossings {
  int crossing = 0, on_edge = 0;
  Lanes t = _mm_setzero_ps(), b1 = _mm_setzero_ps(), b2 = _mm_setzero_ps();
};

SHEER_INLINE LaneCrossings CrossLanes(const PacketRay& ray, const LeafTriangle& tri, int lanes) {
  const float* a = tri.v;
  const float* b = tri.v + 3;
  const float* c = tri.v + 6;
  // Vertices relative to the origin, permuted and sheared into each lane's ray space
  float az = a[ray.kz] - ray.oz, bz = b[ray.kz] - ray.oz, cz = c[ray.kz] - ray.oz;
  Lanes az4 = _mm_set1_ps(az), bz4 = _mm_set1_ps(bz), cz4 = _mm_set1_ps(cz);
  Lanes ax = _mm_sub_ps(_mm_set1_ps(a[ray.kx] - ray.ox), _mm_mul_ps(ray.sx, az4));
  Lanes ay = _mm_sub_ps(_mm_set1_ps(a[ray.ky] - ray.oy), _mm_mul_ps(ray.sy, az4));
  Lanes bx = _mm_sub_ps(_mm_set1_ps(b[ray.kx] - ray.ox), _mm_mul_ps(ray.sx, bz4));
  Lanes by = _mm_sub_ps(_mm_set1_ps(b[ray.ky] - ray.oy), _mm_mul_ps(ray.sy, bz4));
  Lanes cx = _mm_sub_ps(_mm_set1_ps(c[ray.kx] - ray.ox), _mm_mul_ps(ray.sx, cz4));
  Lanes cy = _mm_sub_ps(_mm_set1_ps(c[ray.ky] - ray.oy), _mm_mul_ps(ray.sy, cz4));
  // Scaled barycentric coordinates: mixed signs miss
  Lanes u = _mm_sub_ps(_mm_mul_ps(cx, by), _mm_mul_ps(cy, bx));
  Lanes v = _mm_sub_ps(_mm_mul_ps(ax, cy), _mm_mul_ps(ay, cx));
  Lanes w = _mm_sub_ps(_mm_mul_ps(bx, ay), _mm_mul_ps(by, ax));
  Lanes zero = _mm_setzero_ps();
  Lanes negative = Or(_mm_cmplt_ps(u, zero), _mm_cmplt_ps(v, zero), _mm_cmplt_ps(w, zero));
  Lanes positive = Or(_mm_cmpgt_ps(u, zero), _mm_cmpgt_ps(v, zero), _mm_cmpgt_ps(w, zero));
  LaneCrossings x;
  int unmixed = lanes & ~Bits(_mm_and_ps(negative, positive));
  if (unmixed == 0) return x;
  x.on_edge = unmixed & Bits(Or(_mm_cmpeq_ps(u, zero), _mm_cmpeq_ps(v, zero), _mm_cmpeq_ps(w, zero)));
  if ((unmixed & ~x.on_edge) == 0) return x;
  Lanes det = _mm_add_ps(_mm_add_ps(u, v), w);
  Lanes t_scaled =
      _mm_add_ps(_mm_add_ps(_mm_mul_ps(u, _mm_mul_ps(ray.sz, az4)), _mm_mul_ps(v, _mm_mul_ps(ray.sz, bz4))),
                 _mm_mul_ps(w, _mm_mul_ps(ray.sz, cz4)));
  Lanes inv_det = _mm_div_ps(_mm_set1_ps(1.0f), det);
  x.crossing = unmixed & ~x.on_edge & Bits(_mm_cmpneq_ps(det, zero));
  x.t = _mm_mul_ps(t_scaled, inv_det);
  x.b1 = _mm_mul_ps(v, inv_det);
  x.b2 = _mm_mul_ps(w, inv_det);
  return x;
}

// TraverseLeaves with lanes: the same node steps per lane, the children in the shared order, a
// lane's far child pushed with its own interval. leaf(node, lanes, t0, t1) tests a leaf for its
// lanes and returns each lane's cutoff (TraverseLeaves' leaf value); a lane leaves the walk
// where its walk would stop (an entry that starts beyond its cutoff). False where the origin
// lies on a split plane.
template <class Leaf>
SHEER_INLINE bool WalkPacket(const KdTreeView& tree, const PacketRay& ray, int lanes, Lanes t0, Lanes t1, Leaf& leaf) {
  struct Entry {
    uint32_t node;
    int lanes;
    Lanes t0, t1;
  };
  Entry stack[kTraversalStackSize];
  int sp = 0;
  uint32_t node = 0;
  int alive = lanes;
  const Lanes zero = _mm_setzero_ps(), wider = _mm_set1_ps(1 + kIntervalSlack),
              narrower = _mm_set1_ps(1 - kIntervalSlack);
  for (;;) {
    KdNode n = tree.nodes[node];
    if (!n.IsLeaf()) {
      int a = n.Axis();
      float split = n.Split(), o = ray.origin[a];
      if (o == split) return false;  // the order of the children would depend on the direction
      uint32_t left = node + 1, right = n.RightChild();
      uint32_t near_child = o < split ? left : right, far_child = o < split ? right : left;
      // TraverseLeaves' cases per lane: the near child only (a direction parallel to the plane
      // too), the far child only, or both, the far child from the crossing on
      Lanes d = ray.dir[a];
      Lanes t_split = _mm_div_ps(_mm_set1_ps(split - o), d);
      Lanes near_only = _mm_or_ps(_mm_cmple_ps(t_split, zero), _mm_cmpgt_ps(t_split, _mm_mul_ps(t1, wider)));
      Lanes far_only = _mm_andnot_ps(near_only, _mm_cmplt_ps(t_split, _mm_mul_ps(t0, narrower)));
      int far_lanes = lanes & Bits(far_only);
      int both = lanes & ~Bits(Or(near_only, far_only, _mm_cmpeq_ps(d, zero)));
      int near_lanes = lanes & ~far_lanes;
      if (near_lanes == 0 || (far_lanes | both) == 0) {  // one child for every lane, intervals as they are
        node = near_lanes == 0 ? far_child : near_child;
        continue;
      }
      Lanes both_mask = MaskOf(both);
      Lanes clipped = Select(_mm_cmpgt_ps(t_split, t1), t1, t_split);
      Lanes far_t0 = Select(_mm_cmplt_ps(t_split, t0), t0, clipped);
      stack[sp++] = {far_child, far_lanes | both, Select(both_mask, far_t0, t0), t1};
      t1 = Select(both_mask, clipped, t1);
      node = near_child;
      lanes = near_lanes;
      continue;
    }
    // Next entry front to back; a lane whose entry starts beyond its cutoff is done
    Lanes cutoff = _mm_mul_ps(leaf(n, lanes, t0, t1), wider);
    for (;;) {
      if (sp == 0) return true;
      const Entry& e = stack[--sp];
      int pending = e.lanes & alive;
      int go = pending & Bits(_mm_cmple_ps(e.t0, cutoff));
      alive &= ~(pending & ~go);
      if (go != 0) {
        node = e.node;
        lanes = go;
        t0 = e.t0;
        t1 = e.t1;
        break;
      }
    }
  }
}

// The lanes that tested a triangle lately, a packet's Mailbox: per slot a triangle and the bits
// of the lanes that met it.
struct LaneMailbox {
  uint32_t tri[kMailboxSize];
  int lanes[kMailboxSize];
  LaneMailbox() {
    for (uint32_t i = 0; i < kMailboxSize; ++i) tri[i] = kNoTriangle;
  }
  int Of(uint32_t t) const { return tri[t % kMailboxSize] == t ? lanes[t % kMailboxSize] : 0; }
  void Add(uint32_t t, int bits) {
    uint32_t slot = t % kMailboxSize;
    lanes[slot] = (tri[slot] == t ? lanes[slot] : 0) | bits;
    tri[slot] = t;
  }
};

// The leaf step of TransmittancePacket: Transmittance's leaf step for each lane, every lane's line
// test of a triangle at once. Each lane keeps its product, its last crossing and whether it still
// sees light; its cutoff is its tmax, or -1 once a surface stopped it.
template <class F>
struct TransmittanceLanes {
  const PackedLeafTriangles& leaf_tris;
  const PacketRay& ray;
  const float* tmax;
  const F* surfaces;
  uint32_t* occluder;
  Vec3 tr[kPacketRays];
  alignas(16) float last_t[kPacketRays] = {0, 0, 0, 0};
  int lit = 0;
  Lanes cutoff;        // tmax where lit, else -1
  LaneMailbox missed;  // as Transmittance's, lane by lane

  TransmittanceLanes(const PackedLeafTriangles& leaf_tris_, const PacketRay& ray_, const float* tmax_,
                     const F* surfaces_, uint32_t* occluder_)
      : leaf_tris(leaf_tris_), ray(ray_), tmax(tmax_), surfaces(surfaces_), occluder(occluder_) {}

  // Multiplies lane l's crossing (from leaf reference ref) in; false once its product is 0
  bool Take(int l, const Hit& hit, uint32_t ref) {
    Vec3 f = surfaces[l](hit);
    tr[l] *= f;
    last_t[l] = hit.t;
    if (occluder && f.x == 0 && f.y == 0 && f.z == 0) *occluder = ref;
    return !(tr[l].x == 0 && tr[l].y == 0 && tr[l].z == 0);
  }

  Lanes operator()(KdNode n, int lanes, Lanes, Lanes t1) {
    lanes &= lit;
    uint32_t first = n.TriangleOffset(), last = first + n.TriangleCount();
    if (first == last || lanes == 0) return cutoff;
    struct Crossing {
      float t, u, v;
      uint32_t tri, ref;
    } crossing[kPacketRays][kLeafCrossings];
    int crossings[kPacketRays] = {0, 0, 0, 0};
    Lanes end = _mm_min_ps(_mm_mul_ps(t1, _mm_set1_ps(1 + kIntervalSlack)), _mm_loadu_ps(tmax));
    alignas(16) float leaf_end[kPacketRays];
    _mm_store_ps(leaf_end, end);
    int overflow = 0, found = 0;
    for (uint32_t k = first; k < last; ++k) {
      const LeafTriangle& tri = leaf_tris[k];
      int test = lanes & ~overflow & ~missed.Of(tri.tri);
      if (test == 0) continue;
      LaneCrossings x = CrossLanes(ray, tri, test);
      // Lines that miss it or cross it behind the last crossing never count; crossings beyond the
      // leaf's end are a later leaf's
      int ahead = x.crossing & Bits(_mm_cmpgt_ps(x.t, _mm_load_ps(last_t)));
      int missing = test & ~(ahead | x.on_edge);
      int inside = (ahead & Bits(_mm_cmplt_ps(x.t, end))) | x.on_edge;
      alignas(16) float t[kPacketRays], b1[kPacketRays], b2[kPacketRays];
      if (inside & ~x.on_edge) {
        _mm_store_ps(t, x.t);
        _mm_store_ps(b1, x.b1);
        _mm_store_ps(b2, x.b2);
      }
      for (int rest = inside; rest != 0; rest &= rest - 1) {
        int l = __builtin_ctz(unsigned(rest));
        if (x.on_edge >> l & 1) {
          if (!LineCrossesTriangle(ray.lane[l], tri, &t[l], &b1[l], &b2[l]) || !(t[l] > last_t[l])) {
            missing |= 1 << l;
            continue;
          }
          if (!(t[l] < leaf_end[l])) continue;
        }
        if (crossings[l] == kLeafCrossings) {
          overflow |= 1 << l;
          continue;
        }
        found |= 1 << l;
        int j = crossings[l]++;
        for (; j > 0 && crossing[l][j - 1].t > t[l]; --j) crossing[l][j] = crossing[l][j - 1];
        crossing[l][j] = {t[l], b1[l], b2[l], tri.tri, k};
      }
      if (missing != 0) missed.Add(tri.tri, missing);
    }
    int lit_before = lit;
    for (int rest = found | overflow; rest != 0; rest &= rest - 1) {
      int l = __builtin_ctz(unsigned(rest));
      if (!(overflow >> l & 1)) {
        for (int j = 0; j < crossings[l]; ++j) {
          const Crossing& c = crossing[l][j];
          if (c.t > last_t[l] && !Take(l, Hit{c.t, c.u, c.v, c.tri}, c.ref)) {
            lit &= ~(1 << l);
            break;
          }
        }
        continue;
      }
      // Many crossings in one leaf: take them nearest first, one pass each
      for (;;) {
        Hit hit;
        hit.t = leaf_end[l];
        uint32_t ref = kNoTriangle;
        for (uint32_t k = first; k < last; ++k) {
          const LeafTriangle& tri = leaf_tris[k];
          if (IntersectTriangle(ray.lane[l], tri, last_t[l], &hit)) {
            hit.tri = tri.tri;
            ref = k;
          }
        }
        if (hit.tri == kNoTriangle) break;
        if (!Take(l, hit, ref)) {
          lit &= ~(1 << l);
          break;
        }
      }
    }
    if (lit != lit_before) cutoff = Select(MaskOf(lit), _mm_loadu_ps(tmax), _mm_set1_ps(-1.0f));
    return cutoff;
  }
};

}  // namespace packet

template <class F>
bool TransmittancePacket(const KdTreeView& tree, const PackedLeafTriangles& leaf_tris, const Ray* rays,
                         const float* tmax, int lanes, const F* surfaces, uint32_t* occluder, Vec3* tr) {
  using namespace packet;
  if (lanes == 0) return true;
  PacketRay ray;
  if (!MakePacketRay(rays, lanes, &ray)) return false;
  TransmittanceLanes<F> leaf(leaf_tris, ray, tmax, surfaces, occluder);
  // Transmittance's start, lane by lane: the cached occluder, then the interval in the scene's box
  alignas(16) float t0[kPacketRays] = {0, 0, 0, 0}, t1[kPacketRays] = {0, 0, 0, 0};
  int walk = 0;
  for (int l = 0; l < kPacketRays; ++l) {
    if (!(lanes >> l & 1)) continue;
    leaf.tr[l] = Vec3(1.0f);
    if (occluder && *occluder != kNoTriangle &&
        CrossesOpaque(ray.lane[l], leaf_tris[*occluder], tmax[l], surfaces[l])) {
      leaf.tr[l] = Vec3(0.0f);
      continue;
    }
    t1[l] = tmax[l];
    if (tree.node_count > 0 && !tree.bounds.Empty() && RayBoxInterval(rays[l], tree.bounds, &t0[l], &t1[l]))
      walk |= 1 << l;
  }
  leaf.lit = walk;
  leaf.cutoff = _mm_loadu_ps(tmax);
  if (walk != 0 && !WalkPacket(tree, ray, walk, _mm_load_ps(t0), _mm_load_ps(t1), leaf)) return false;
  for (int l = 0; l < kPacketRays; ++l) {
    if (!(lanes >> l & 1)) continue;
    Vec3 v = leaf.tr[l];
    tr[l] = v.x == 0 && v.y == 0 && v.z == 0 ? Vec3(0.0f) : v;
  }
  return true;
}

#else

template <class F>
bool TransmittancePacket(const KdTreeView&, const PackedLeafTriangles&, const Ray*, const float*, int, const F*,
                         uint32_t*, Vec3*) {
  return false;
}

#endif

}  // namespace sheer
