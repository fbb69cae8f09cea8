// Scene loading: JSON scene files and OBJ/MTL models (DESIGN.md section 7).
// Bad input throws sheer::Error with `file:line: message`; docs/scene-format.md describes the formats.
#pragma once

#include <string>

#include "scene/scene.h"

namespace sheer {

// A .json scene file or a bare .obj model (by extension, case-insensitive).
Scene LoadScene(const std::string& path);

// A JSON scene file (docs/scene-format.md).
Scene LoadJsonScene(const std::string& path);

// A bare OBJ: the camera framed on the bounds looking along -z, one point light at the camera
// (unless the model has emitters, which become point lights of their own).
Scene LoadObjScene(const std::string& obj_path);

// Appends the OBJ's triangles and MTL materials to scene. Materials are shared by name with
// those already in the scene. Every group of emitting triangles (MTL Ke) also becomes a point
// light just in front of its area-weighted centre.
void LoadObj(const std::string& obj_path, Scene* scene);

}  // namespace sheer
