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

}  // namespace sheer
