// Camera control of the viewer: fly moves (WASD/QE), mouse turns, the camera ray through a pixel
// of the traced image, and how an image of one aspect fits a window region of another.
#pragma once

#include "base/math.h"
#include "scene/scene.h"

namespace sheer {

// Moves the camera in its own frame: +forward toward the target, +right, +up along camera.up.
// The target moves with it, so the view direction is kept.
void MoveCamera(Camera* camera, float forward, float right, float up);

// Turns the view direction by yaw (about camera.up, positive turns left) and pitch (positive
// looks up), in radians. Pitch stops short of looking straight along camera.up.
void TurnCamera(Camera* camera, float yaw, float pitch);

// The primary ray through pixel (x, y) of a width x height image (row 0 at the top), through the
// pixel centre for integer coordinates, unit direction.
Ray CameraRay(const Camera& camera, int width, int height, float x, float y);

// A rectangle of a window, in pixels, origin at the bottom left (OpenGL viewport order).
struct Viewport {
  int x = 0, y = 0, width = 0, height = 0;
  bool Contains(double px, double py) const { return px >= x && px < x + width && py >= y && py < y + height; }
};

// The largest rectangle of the image's aspect centred in `region` (letterbox or pillarbox).
Viewport FitAspect(const Viewport& region, int image_width, int image_height);

}  // namespace sheer
