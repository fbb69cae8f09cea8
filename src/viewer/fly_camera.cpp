#include "viewer/fly_camera.h"

#include <algorithm>
#include <cmath>

namespace sheer {

namespace {

// Rotates v about the unit axis by angle (Rodrigues).
Vec3 Rotate(Vec3 v, Vec3 axis, float angle) {
  float c = std::cos(angle), s = std::sin(angle);
  return v * c + Cross(axis, v) * s + axis * (Dot(axis, v) * (1 - c));
}

}  // namespace

void MoveCamera(Camera* camera, float forward, float right, float up) {
  Vec3 f = Normalize(camera->target - camera->position);
  Vec3 u = Normalize(camera->up);
  Vec3 r = Normalize(Cross(f, u));
  Vec3 delta = f * forward + r * right + u * up;
  camera->position += delta;
  camera->target += delta;
}

void TurnCamera(Camera* camera, float yaw, float pitch) {
  Vec3 offset = camera->target - camera->position;
  float distance = Length(offset);
  Vec3 f = offset / distance;
  Vec3 u = Normalize(camera->up);
  f = Rotate(f, u, yaw);
  // Keep the direction at least about 1 degree away from the up axis.
  constexpr float kMaxElevation = 0.5f * kPi - 0.02f;
  float elevation = std::asin(Clamp(Dot(f, u), -1.0f, 1.0f));
  float target_elevation = Clamp(elevation + pitch, -kMaxElevation, kMaxElevation);
  Vec3 r = Normalize(Cross(f, u));
  f = Rotate(f, r, target_elevation - elevation);
  camera->target = camera->position + Normalize(f) * distance;
}

Ray CameraRay(const Camera& camera, int width, int height, float x, float y) {
  Vec3 f = Normalize(camera.target - camera.position);
  Vec3 r = Normalize(Cross(f, camera.up));
  Vec3 u = Cross(r, f);
  float tan_half = std::tan(0.5f * camera.fov_y * kPi / 180.0f);
  float aspect = float(width) / float(height);
  float sx = (2.0f * (x + 0.5f) / float(width) - 1.0f) * tan_half * aspect;
  float sy = (1.0f - 2.0f * (y + 0.5f) / float(height)) * tan_half;
  return {camera.position, Normalize(f + r * sx + u * sy)};
}

Viewport FitAspect(const Viewport& region, int image_width, int image_height) {
  Viewport v = region;
  if (region.width <= 0 || region.height <= 0 || image_width <= 0 || image_height <= 0) return v;
  // Compare region.width / region.height with image_width / image_height in integers.
  if (int64_t(region.width) * image_height > int64_t(region.height) * image_width) {
    v.width = std::max(1, int(int64_t(region.height) * image_width / image_height));
    v.x = region.x + (region.width - v.width) / 2;
  } else {
    v.height = std::max(1, int(int64_t(region.width) * image_height / image_width));
    v.y = region.y + (region.height - v.height) / 2;
  }
  return v;
}

}  // namespace sheer
