// Synthetic scenes that stress a kd-tree builder: a flat curtain lying in an axis plane, a soup of
// random triangles of random sizes, and touching cubes of coplanar grid faces. The tests and
// `sheer kdtree --synthetic` build the same geometry.
#pragma once

#include <string>
#include <vector>

#include "scene/scene.h"

namespace sheer {

// The names SyntheticScene knows: "flat", "soup", "coplanar".
std::vector<std::string> SyntheticSceneNames();

// The triangles of a synthetic scene; throws sheer::Error for an unknown name.
Triangles SyntheticScene(const std::string& name);

// The pieces they are made of. A triangle with its face normal (material 0).
void AddTriangle(Triangles* t, Vec3 a, Vec3 b, Vec3 c);
// A grid of nu x nv quads (two triangles each) spanning origin + [0,1]^2 along edges u and v.
void AddGrid(Triangles* t, Vec3 origin, Vec3 u, Vec3 v, int nu, int nv);
// Two touching unit cubes whose faces are n x n grids: coplanar triangles sharing edges, and the
// shared face twice.
void AddTouchingGridCubes(Triangles* t, int n);

}  // namespace sheer
