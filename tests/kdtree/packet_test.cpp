// Packets of rays (kdtree/packet.h), from one origin or from many: the hits and the shadow-ray
// transmittance of the walk together are those of the rays one by one, bit for bit, at four lanes
// and (where the CPU has AVX2 or AVX-512) at eight and sixteen, and the packets the walk cannot
// take are refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "kdtree/packet.h"
#include "kdtree_test_util.h"
#include "scene/load.h"

namespace sheer::test {
namespace {

struct PacketScene {
  std::unique_ptr<TestMesh> mesh;
  KdTree<CpuBackend> tree;
  thrust::host_vector<LeafTriangle> leaf_tris;
  explicit PacketScene(const Triangles& t) : mesh(std::make_unique<TestMesh>(t)) {
    ZhouBuilder<CpuBackend> builder;
    builder.Build(mesh->View(), &tree);
    leaf_tris.resize(mesh->View().count);
    PackTriangles<CpuBackend>(mesh->View(), Data(leaf_tris));
  }
  PackedLeafTriangles Leaves() const { return PackedLeafTriangles{tree.View().indices, Data(leaf_tris)}; }
};

bool SameHit(const Hit& a, const Hit& b) {
  return std::memcmp(&a.t, &b.t, sizeof(float)) == 0 && std::memcmp(&a.u, &b.u, sizeof(float)) == 0 &&
         std::memcmp(&a.v, &b.v, sizeof(float)) == 0 && a.tri == b.tri;
}

std::string Describe(const Ray& r, const Hit& packet, const Hit& single) {
  return "ray d=(" + std::to_string(r.d.x) + "," + std::to_string(r.d.y) + "," + std::to_string(r.d.z) +
         "): packet tri " + std::to_string(int(packet.tri)) + " t " + std::to_string(packet.t) + ", single tri " +
         std::to_string(int(single.tri)) + " t " + std::to_string(single.t);
}

struct PacketCheck {
  int lanes = 0, walked = 0, hits = 0, mismatches = 0;
  std::string first;
};

// A point in [-1, 1]^3 for pixel (x, y) and lane l, scattered.
Vec3 Jitter(int x, int y, int l) {
  auto f = [](uint32_t h) { return float(h % 2001u) / 1000.0f - 1.0f; };
  uint32_t h = uint32_t(x) * 73856093u ^ uint32_t(y) * 19349663u ^ uint32_t(l) * 83492791u;
  return Vec3(f(h), f(h * 2654435761u), f(h * 2246822519u));
}

// A pinhole image of size x size pixels from eye toward target, in packets of kPacketRays
// neighbouring pixels of a row walked width lanes at a time, each answered lane's hit against
// IntersectClosest's. Where spread > 0 each ray starts at its own point within spread of the eye
// (a packet of rays from many origins, as a level of reflection and transmission rays).
PacketCheck CheckCameraPackets(const PacketScene& s, Vec3 eye, Vec3 target, int size, int width, float spread = 0) {
  PacketCheck c;
  Vec3 forward = Normalize(target - eye);
  Vec3 right = Normalize(Cross(forward, std::fabs(forward.y) > 0.99f ? Vec3(1, 0, 0) : Vec3(0, 1, 0)));
  Vec3 up = Cross(right, forward);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; x += kPacketRays) {
      Ray rays[kPacketRays];
      for (int l = 0; l < kPacketRays; ++l) {
        float sx = 2 * (float(x + l) + 0.5f) / float(size) - 1, sy = 1 - 2 * (float(y) + 0.5f) / float(size);
        rays[l] = Ray{eye + Jitter(x, y, l) * spread, Normalize(forward + right * (0.7f * sx) + up * (0.7f * sy))};
      }
      Hit packet[kPacketRays];
      int answered = IntersectClosestPacket(s.tree.View(), s.Leaves(), rays, (1 << kPacketRays) - 1, width, packet);
      c.lanes += kPacketRays;
      for (int l = 0; l < kPacketRays; ++l) {
        if (!(answered >> l & 1)) continue;
        c.walked++;
        Hit single;
        IntersectClosest(s.tree.View(), s.Leaves(), rays[l], 0.0f, kInfinity, &single);
        c.hits += single.tri != kNoTriangle;
        if (!SameHit(packet[l], single) && c.mismatches++ == 0) c.first = Describe(rays[l], packet[l], single);
      }
    }
  return c;
}

Triangles DefaultRoomWithSheet() {
  Scene scene = LoadScene(std::string(SHEER_SOURCE_DIR) + "/scenes/default.json");
  Triangles t = scene.triangles;
  AddGrid(&t, Vec3(-1.1f, 0.3f, -0.15f), Vec3(2.2f, 0, 0.05f), Vec3(0, 2.15f, 0), 100, 64);
  return t;
}

// The widths this CPU walks: 4, 8 where it has AVX2, 16 where it has AVX-512.
std::vector<int> Widths() {
  std::vector<int> widths;
  for (int w : {4, 8, 16})
    if (PacketWidth() >= w) widths.push_back(w);
  return widths;
}

// check(name, scene, origin, target, size, width) for every synthetic scene and the default room
// with a curtain-sized sheet, each from three origins (outside, outside on another side, inside)
// toward its centre (size: the scene's largest extent), at every width this CPU walks.
template <class F>
void ForEachView(F check) {
  std::vector<std::pair<std::string, Triangles>> scenes;
  for (const std::string& name : SyntheticSceneNames()) scenes.emplace_back(name, SyntheticScene(name));
  scenes.emplace_back("default room", DefaultRoomWithSheet());
  for (const auto& [name, triangles] : scenes) {
    PacketScene s(triangles);
    Aabb b = s.tree.View().bounds;
    Vec3 centre = b.Center();
    float r = MaxComponent(b.Extent());
    const Vec3 origins[] = {centre + Vec3(0.13f, 0.21f, 1.3f) * r, centre + Vec3(-0.9f, 0.7f, -0.8f) * r,
                            centre + Vec3(0.071f, 0.033f, 0.19f) * r};
    for (const Vec3& origin : origins)
      for (int width : Widths()) check(name, s, origin, centre + Vec3(0.05f, -0.1f, 0.02f) * r, r, width);
  }
}

// Every synthetic scene and the default room with a curtain-sized sheet, seen from outside and
// from inside, at every width: the packets' hits are the single rays' hits, and most rays are
// walked together (a packet is refused where its rays' axis permutations differ, or the eye
// lies on a split plane the walk meets).
TEST(Packet, HitsAreTheSingleRayHitsBitForBit) {
  ASSERT_GT(PacketWidth(), 0) << "no packet walk on this target";
  ForEachView([](const std::string& name, const PacketScene& s, Vec3 eye, Vec3 target, float, int width) {
    PacketCheck c = CheckCameraPackets(s, eye, target, 64, width);
    EXPECT_EQ(c.mismatches, 0) << name << ", width " << width << ": " << c.first;
    EXPECT_GT(c.walked, c.lanes / 2) << name << ", width " << width << ": packets refused";
    EXPECT_GT(c.hits, 0) << name;
  });
}

// A surface for shadow rays: every fifth triangle opaque, the others coloured by triangle and by
// where the ray crosses them (so the crossing's barycentric weights matter too), scaled per lane.
struct TestSurface {
  float scale = 1;
  Vec3 operator()(const Hit& h) const {
    if (h.tri % 5 == 0) return Vec3(0.0f);
    return Vec3(0.9f, 0.6f + 0.3f * h.u, 0.5f + 0.4f * h.v) * (scale * (0.7f + 0.03f * float(h.tri % 9)));
  }
};

bool SameVec3(const Vec3& a, const Vec3& b) { return std::memcmp(&a, &b, sizeof(Vec3)) == 0; }

struct ShadowCheck {
  int lanes = 0, walked = 0, blocked = 0, partial = 0, mismatches = 0;
  std::string first;
};

// Shadow rays from light to size x size points of a pinhole grid toward target, kPacketRays
// neighbours a packet walked width lanes at a time (each lane with its own surface and tmax, some
// lanes left out), each answered lane's transmittance against Transmittance's, one shadow cache
// for the packets as the tracer keeps it. Where spread > 0 each ray starts at its own point
// within spread of the light.
ShadowCheck CheckShadowPackets(const PacketScene& s, Vec3 light, Vec3 target, float reach, int size, int width,
                               float spread = 0) {
  ShadowCheck c;
  Vec3 forward = Normalize(target - light);
  Vec3 right = Normalize(Cross(forward, std::fabs(forward.y) > 0.99f ? Vec3(1, 0, 0) : Vec3(0, 1, 0)));
  Vec3 up = Cross(right, forward);
  uint32_t occluder = kNoTriangle;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; x += kPacketRays) {
      Ray rays[kPacketRays];
      float tmax[kPacketRays];
      TestSurface surfaces[kPacketRays];
      LaneSurface lane_surfaces[kPacketRays];
      for (int l = 0; l < kPacketRays; ++l) {
        float sx = 2 * (float(x + l) + 0.5f) / float(size) - 1, sy = 1 - 2 * (float(y) + 0.5f) / float(size);
        rays[l] = Ray{light + Jitter(x, y, l) * spread, Normalize(forward + right * (0.6f * sx) + up * (0.6f * sy))};
        tmax[l] = reach * (0.2f + 0.8f * float((x + 3 * y + 5 * l) % 11) / 10);
        surfaces[l].scale = 1.0f - 0.05f * float(l);
        lane_surfaces[l] = {[](const void* f, const Hit& h) { return (*static_cast<const TestSurface*>(f))(h); },
                            &surfaces[l]};
      }
      int all = (1 << kPacketRays) - 1;
      int lanes = (x / kPacketRays + y) % 7 == 0 ? all & ~4 : all;  // now and then lane 2 is left out
      Vec3 packet[kPacketRays];
      int answered =
          TransmittancePacket(s.tree.View(), s.Leaves(), rays, tmax, lanes, width, lane_surfaces, &occluder, packet);
      EXPECT_EQ(answered & ~lanes, 0) << "a lane left out was answered";
      for (int l = 0; l < kPacketRays; ++l) {
        if (!(lanes >> l & 1)) continue;
        c.lanes++;
        if (!(answered >> l & 1)) continue;
        c.walked++;
        Vec3 single = Transmittance(s.tree.View(), s.Leaves(), rays[l], tmax[l], surfaces[l]);
        c.blocked += single == Vec3(0.0f);
        c.partial += single != Vec3(0.0f) && single != Vec3(1.0f);
        if (!SameVec3(packet[l], single) && c.mismatches++ == 0)
          c.first = "ray d=(" + std::to_string(rays[l].d.x) + "," + std::to_string(rays[l].d.y) + "," +
                    std::to_string(rays[l].d.z) + ") tmax " + std::to_string(tmax[l]) + ": packet " +
                    std::to_string(packet[l].y) + ", single " + std::to_string(single.y);
      }
    }
  return c;
}

// Shadow rays from lights inside and outside the scene through translucent and opaque layers, at
// every width: the packets' transmittance is the single rays', bit for bit, whatever the shadow
// cache holds.
TEST(Packet, TransmittanceIsTheSingleRaysBitForBit) {
  ASSERT_GT(PacketWidth(), 0) << "no packet walk on this target";
  ForEachView([](const std::string& name, const PacketScene& s, Vec3 light, Vec3 target, float size, int width) {
    ShadowCheck c = CheckShadowPackets(s, light, target, 2.5f * size, 64, width);
    EXPECT_EQ(c.mismatches, 0) << name << ", width " << width << ": " << c.first;
    EXPECT_GT(c.walked, c.lanes / 2) << name << ", width " << width << ": packets refused";
    EXPECT_GT(c.blocked, 0) << name;
    EXPECT_GT(c.partial, 0) << name;
  });
}

// Packets of rays from many origins (each within a fifth of the scene's size of the view's
// origin, some of them inside objects) whose directions share their signs: the same hits and
// transmittance as one by one, bit for bit, at every width; a packet whose directions' signs
// differ is refused.
TEST(Packet, RaysFromManyOriginsAreTheSingleRaysBitForBit) {
  ASSERT_GT(PacketWidth(), 0) << "no packet walk on this target";
  ForEachView([](const std::string& name, const PacketScene& s, Vec3 eye, Vec3 target, float size, int width) {
    PacketCheck c = CheckCameraPackets(s, eye, target, 64, width, 0.2f * size);
    EXPECT_EQ(c.mismatches, 0) << name << ", width " << width << ": " << c.first;
    EXPECT_GT(c.walked, c.lanes / 4) << name << ", width " << width << ": packets refused";
    EXPECT_GT(c.hits, 0) << name;
    ShadowCheck t = CheckShadowPackets(s, eye, target, 2.5f * size, 64, width, 0.2f * size);
    EXPECT_EQ(t.mismatches, 0) << name << ", width " << width << ": " << t.first;
    EXPECT_GT(t.walked, t.lanes / 4) << name << ", width " << width << ": packets refused";
    EXPECT_GT(t.blocked, 0) << name;
    EXPECT_GT(t.partial, 0) << name;
  });
}

// The eye on the root's split plane: the children's order would depend on each ray's direction,
// so the walk refuses the packet at every width (the caller traces its rays one by one).
TEST(Packet, EyeOnASplitPlaneIsRefused) {
  Triangles t;
  AddGrid(&t, Vec3(-1, -1, 0), Vec3(2, 0, 0), Vec3(0, 2, 0), 16, 16);
  AddGrid(&t, Vec3(-1, 0, -1), Vec3(2, 0, 0), Vec3(0, 0, 2), 16, 16);
  PacketScene s(t);
  KdNode root = s.tree.nodes[0];
  ASSERT_FALSE(root.IsLeaf());
  Vec3 eye(0.3f, 0.4f, 2.0f);
  eye[root.Axis()] = root.Split();
  Ray rays[kPacketRays];
  for (int l = 0; l < kPacketRays; ++l) rays[l] = Ray{eye, Normalize(Vec3(0.05f * float(l) - 0.15f, -0.2f, -1))};
  Hit hits[kPacketRays];
  for (int width : Widths())
    EXPECT_EQ(IntersectClosestPacket(s.tree.View(), s.Leaves(), rays, (1 << kPacketRays) - 1, width, hits), 0)
        << "width " << width;
}

// Rays that do not share their origin and whose directions' signs differ (a component 0 or of the
// other sign), a zero direction, and a packet of one ray are refused: the group of lanes holding
// them goes unanswered, the other groups not. From many origins with the same signs they are not.
TEST(Packet, DifferentOriginsAndSignsZeroDirectionsAndLoneRaysAreRefused) {
  Triangles t;
  AddGrid(&t, Vec3(-1, -1, 0), Vec3(2, 0, 0), Vec3(0, 2, 0), 8, 8);
  PacketScene s(t);
  Ray rays[kPacketRays];
  for (int l = 0; l < kPacketRays; ++l)
    rays[l] = Ray{Vec3(0.01f, 0.02f, 3), Normalize(Vec3(0.015f * float(l + 1), 0.01f, -1))};
  const int all = (1 << kPacketRays) - 1;
  for (int width : Widths()) {
    Hit hits[kPacketRays];
    ASSERT_EQ(IntersectClosestPacket(s.tree.View(), s.Leaves(), rays, all, width, hits), all) << "width " << width;
    for (int l = 0; l < kPacketRays; ++l) EXPECT_NE(hits[l].tri, kNoTriangle);
    int other_group = all & ~((1 << width) - 1);  // the lanes walked apart from lanes 0-3
    Ray moved[kPacketRays];
    std::copy(rays, rays + kPacketRays, moved);
    moved[2].o.x += 1e-3f;
    EXPECT_EQ(IntersectClosestPacket(s.tree.View(), s.Leaves(), moved, all, width, hits), all);
    moved[1].d.x = -moved[1].d.x;
    EXPECT_EQ(IntersectClosestPacket(s.tree.View(), s.Leaves(), moved, all, width, hits), other_group);
    moved[1].d = rays[1].d;
    moved[1].d.y = 0;
    EXPECT_EQ(IntersectClosestPacket(s.tree.View(), s.Leaves(), moved, all, width, hits), other_group);
    std::copy(rays, rays + kPacketRays, moved);
    moved[3].d = Vec3(0.0f);
    EXPECT_EQ(IntersectClosestPacket(s.tree.View(), s.Leaves(), moved, all, width, hits), other_group);
    EXPECT_EQ(IntersectClosestPacket(s.tree.View(), s.Leaves(), rays, 1 << 5, width, hits), 0);
  }
}

}  // namespace
}  // namespace sheer::test
