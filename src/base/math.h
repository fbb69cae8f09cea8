// Small vector maths shared by every stage; compiled by both backends.
#pragma once

#include <cmath>

#include "base/common.h"

namespace sheer {

struct Vec3 {
  float x = 0, y = 0, z = 0;

  SHEER_CPU_GPU Vec3() {}
  SHEER_CPU_GPU Vec3(float x_, float y_, float z_) : x(x_), y(y_), z(z_) {}
  SHEER_CPU_GPU explicit Vec3(float s) : x(s), y(s), z(s) {}

  SHEER_CPU_GPU float operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  SHEER_CPU_GPU float& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }

  SHEER_CPU_GPU Vec3& operator+=(Vec3 b) {
    x += b.x;
    y += b.y;
    z += b.z;
    return *this;
  }
  SHEER_CPU_GPU Vec3& operator-=(Vec3 b) {
    x -= b.x;
    y -= b.y;
    z -= b.z;
    return *this;
  }
  SHEER_CPU_GPU Vec3& operator*=(Vec3 b) {
    x *= b.x;
    y *= b.y;
    z *= b.z;
    return *this;
  }
  SHEER_CPU_GPU Vec3& operator*=(float s) {
    x *= s;
    y *= s;
    z *= s;
    return *this;
  }
};

SHEER_CPU_GPU inline Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
SHEER_CPU_GPU inline Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
SHEER_CPU_GPU inline Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
SHEER_CPU_GPU inline Vec3 operator*(Vec3 a, Vec3 b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
SHEER_CPU_GPU inline Vec3 operator*(Vec3 a, float s) { return {a.x * s, a.y * s, a.z * s}; }
SHEER_CPU_GPU inline Vec3 operator*(float s, Vec3 a) { return {a.x * s, a.y * s, a.z * s}; }
SHEER_CPU_GPU inline Vec3 operator/(Vec3 a, float s) { return a * (1.0f / s); }
SHEER_CPU_GPU inline Vec3 operator/(Vec3 a, Vec3 b) { return {a.x / b.x, a.y / b.y, a.z / b.z}; }
SHEER_CPU_GPU inline bool operator==(Vec3 a, Vec3 b) { return a.x == b.x && a.y == b.y && a.z == b.z; }
SHEER_CPU_GPU inline bool operator!=(Vec3 a, Vec3 b) { return !(a == b); }

SHEER_CPU_GPU inline float Dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
SHEER_CPU_GPU inline Vec3 Cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
SHEER_CPU_GPU inline float LengthSquared(Vec3 a) { return Dot(a, a); }
SHEER_CPU_GPU inline float Length(Vec3 a) { return sqrtf(Dot(a, a)); }
SHEER_CPU_GPU inline Vec3 Normalize(Vec3 a) { return a / Length(a); }
// fmaxf and fminf, bit for bit (a NaN operand gives the other one; equal values give a), inline on
// the host too: GCC calls glibc for them unless math may ignore NaNs, and the shading and traversal
// code calls them per ray.
SHEER_CPU_GPU inline float FMax(float a, float b) {
#if defined(__CUDA_ARCH__)
  return fmaxf(a, b);
#else
  return a >= b ? a : (b == b ? b : a);
#endif
}
SHEER_CPU_GPU inline float FMin(float a, float b) {
#if defined(__CUDA_ARCH__)
  return fminf(a, b);
#else
  return a <= b ? a : (b == b ? b : a);
#endif
}
SHEER_CPU_GPU inline Vec3 Min(Vec3 a, Vec3 b) { return {FMin(a.x, b.x), FMin(a.y, b.y), FMin(a.z, b.z)}; }
SHEER_CPU_GPU inline Vec3 Max(Vec3 a, Vec3 b) { return {FMax(a.x, b.x), FMax(a.y, b.y), FMax(a.z, b.z)}; }
SHEER_CPU_GPU inline Vec3 Abs(Vec3 a) { return {fabsf(a.x), fabsf(a.y), fabsf(a.z)}; }
SHEER_CPU_GPU inline float MaxComponent(Vec3 a) { return FMax(a.x, FMax(a.y, a.z)); }
SHEER_CPU_GPU inline float MinComponent(Vec3 a) { return FMin(a.x, FMin(a.y, a.z)); }
SHEER_CPU_GPU inline float Average(Vec3 a) { return (a.x + a.y + a.z) * (1.0f / 3.0f); }
SHEER_CPU_GPU inline bool IsFinite(float v) {
#if defined(__CUDA_ARCH__)
  return isfinite(v);
#else
  return std::isfinite(v);
#endif
}
SHEER_CPU_GPU inline bool IsFinite(Vec3 a) { return IsFinite(a.x) && IsFinite(a.y) && IsFinite(a.z); }
SHEER_CPU_GPU inline float Clamp(float v, float lo, float hi) { return FMin(FMax(v, lo), hi); }
SHEER_CPU_GPU inline Vec3 Lerp(float t, Vec3 a, Vec3 b) { return a * (1 - t) + b * t; }
SHEER_CPU_GPU inline Vec3 Exp(Vec3 a) { return {expf(a.x), expf(a.y), expf(a.z)}; }
SHEER_CPU_GPU inline Vec3 Pow(Vec3 a, float e) { return {powf(a.x, e), powf(a.y, e), powf(a.z, e)}; }

// Index of the largest component (ties go to the lower axis).
SHEER_CPU_GPU inline int MaxAxis(Vec3 a) { return a.x >= a.y ? (a.x >= a.z ? 0 : 2) : (a.y >= a.z ? 1 : 2); }

// Axis-aligned bounding box; an empty box has lo > hi.
struct Aabb {
  Vec3 lo = Vec3(kInfinity);
  Vec3 hi = Vec3(-kInfinity);

  SHEER_CPU_GPU Aabb() {}
  SHEER_CPU_GPU Aabb(Vec3 lo_, Vec3 hi_) : lo(lo_), hi(hi_) {}

  SHEER_CPU_GPU bool Empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
  SHEER_CPU_GPU Vec3 Extent() const { return hi - lo; }
  SHEER_CPU_GPU Vec3 Center() const { return (lo + hi) * 0.5f; }
  SHEER_CPU_GPU void Grow(Vec3 p) {
    lo = Min(lo, p);
    hi = Max(hi, p);
  }
  SHEER_CPU_GPU void Grow(const Aabb& b) {
    lo = Min(lo, b.lo);
    hi = Max(hi, b.hi);
  }
  SHEER_CPU_GPU float SurfaceArea() const {
    if (Empty()) return 0;
    Vec3 e = Extent();
    return 2 * (e.x * e.y + e.y * e.z + e.z * e.x);
  }
};

SHEER_CPU_GPU inline Aabb Union(Aabb a, const Aabb& b) {
  a.Grow(b);
  return a;
}
SHEER_CPU_GPU inline Aabb Intersection(const Aabb& a, const Aabb& b) { return {Max(a.lo, b.lo), Min(a.hi, b.hi)}; }

struct Ray {
  Vec3 o;
  Vec3 d;
};

// Orthonormal frame with n as its z axis (Duff et al. 2017).
struct Frame {
  Vec3 s, t, n;

  SHEER_CPU_GPU static Frame FromZ(Vec3 n) {
    float sign = copysignf(1.0f, n.z);
    float a = -1.0f / (sign + n.z);
    float b = n.x * n.y * a;
    Frame f;
    f.s = Vec3(1 + sign * n.x * n.x * a, sign * b, -sign * n.x);
    f.t = Vec3(b, sign + n.y * n.y * a, -n.y);
    f.n = n;
    return f;
  }
  SHEER_CPU_GPU Vec3 ToLocal(Vec3 v) const { return {Dot(v, s), Dot(v, t), Dot(v, n)}; }
  SHEER_CPU_GPU Vec3 ToWorld(Vec3 v) const { return s * v.x + t * v.y + n * v.z; }
};

// Offsets a ray origin along the geometric normal, scaled to the point's magnitude,
// so a spawned ray does not hit the surface it leaves.
SHEER_CPU_GPU inline Vec3 OffsetRayOrigin(Vec3 p, Vec3 ng, Vec3 dir) {
  float scale = 1e-4f * FMax(1.0f, MaxComponent(Abs(p)));
  return Dot(dir, ng) >= 0 ? p + ng * scale : p - ng * scale;
}

}  // namespace sheer
