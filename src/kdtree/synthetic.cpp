#include "kdtree/synthetic.h"

#include "base/error.h"
#include "base/rng.h"

namespace sheer {

void AddTriangle(Triangles* t, Vec3 a, Vec3 b, Vec3 c) {
  Vec3 n = Cross(b - a, c - a);
  n = LengthSquared(n) > 0 ? Normalize(n) : Vec3(0, 0, 1);
  t->push_back(a, b, c, n, n, n, 0);
}

// A grid of quads (two triangles each) spanning origin + [0,1]^2 along edges u and v.
void AddGrid(Triangles* t, Vec3 origin, Vec3 u, Vec3 v, int nu, int nv) {
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      Vec3 p00 = origin + u * (float(i) / nu) + v * (float(j) / nv);
      Vec3 p10 = origin + u * (float(i + 1) / nu) + v * (float(j) / nv);
      Vec3 p01 = origin + u * (float(i) / nu) + v * (float(j + 1) / nv);
      Vec3 p11 = origin + u * (float(i + 1) / nu) + v * (float(j + 1) / nv);
      AddTriangle(t, p00, p10, p11);
      AddTriangle(t, p00, p11, p01);
    }
}

void AddTouchingGridCubes(Triangles* t, int n) {
  for (float x0 : {0.0f, 1.0f}) {
    AddGrid(t, Vec3(x0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), n, n);
    AddGrid(t, Vec3(x0, 0, 1), Vec3(1, 0, 0), Vec3(0, 1, 0), n, n);
    AddGrid(t, Vec3(x0, 0, 0), Vec3(1, 0, 0), Vec3(0, 0, 1), n, n);
    AddGrid(t, Vec3(x0, 1, 0), Vec3(1, 0, 0), Vec3(0, 0, 1), n, n);
    AddGrid(t, Vec3(x0, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), n, n);
    AddGrid(t, Vec3(x0 + 1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), n, n);
  }
}

namespace {

// x, y, z drawn in that order (a constructor's arguments have no evaluation order).
Vec3 RandomIn(Rng& rng, float lo, float hi) {
  float x = lo + (hi - lo) * rng.Uniform();
  float y = lo + (hi - lo) * rng.Uniform();
  float z = lo + (hi - lo) * rng.Uniform();
  return Vec3(x, y, z);
}

Vec3 RandomDirection(Rng& rng) {
  for (;;) {
    Vec3 d = RandomIn(rng, -1, 1);
    float l = LengthSquared(d);
    if (l > 1e-4f && l <= 1) return d / std::sqrt(l);
  }
}

}  // namespace

std::vector<std::string> SyntheticSceneNames() { return {"flat", "soup", "coplanar"}; }

Triangles SyntheticScene(const std::string& name) {
  Triangles t;
  if (name == "flat") {
    // A curtain of 12.8k triangles lying flat in the plane z = 0
    AddGrid(&t, Vec3(-1, 0, 0), Vec3(2, 0, 0), Vec3(0, 2.2f, 0), 100, 64);
  } else if (name == "soup") {
    // 10k triangles of random sizes and orientations in a 10 m cube
    Rng rng(14);
    for (int i = 0; i < 10000; ++i) {
      Vec3 c = RandomIn(rng, -5, 5);
      float size = 0.05f + 0.5f * rng.Uniform() * rng.Uniform();
      Vec3 a = c + RandomDirection(rng) * size;
      Vec3 b = c + RandomDirection(rng) * size;
      AddTriangle(&t, a, b, c + RandomDirection(rng) * size);
    }
  } else if (name == "coplanar") {
    AddTouchingGridCubes(&t, 24);
  } else {
    std::string known;
    for (const std::string& n : SyntheticSceneNames()) known += (known.empty() ? "" : ", ") + n;
    throw Error("unknown synthetic scene '" + name + "' (known: " + known + ")");
  }
  return t;
}

}  // namespace sheer
