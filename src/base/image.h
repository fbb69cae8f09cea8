// Images: linear float RGB in memory; PNG (sRGB, 8 bit) and PFM (linear float) on disk.
// The sRGB conversion lives here and nowhere else.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "base/common.h"
#include "base/math.h"

namespace sheer {

struct Image {
  int width = 0;
  int height = 0;
  std::vector<Vec3> pixels;  // row-major, row 0 at the top, linear radiance

  Image() = default;
  Image(int w, int h) : width(w), height(h), pixels(size_t(w) * size_t(h)) {}
  Vec3& At(int x, int y) { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
  const Vec3& At(int x, int y) const { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
};

// sRGB transfer function (IEC 61966-2-1) on one linear channel in [0, 1].
SHEER_CPU_GPU inline float LinearToSrgb(float v) {
  v = v < 0 ? 0 : (v > 1 ? 1 : v);
  return v <= 0.0031308f ? 12.92f * v : 1.055f * powf(v, 1.0f / 2.4f) - 0.055f;
}
SHEER_CPU_GPU inline float SrgbToLinear(float v) {
  return v <= 0.04045f ? v / 12.92f : powf((v + 0.055f) / 1.055f, 2.4f);
}
// Linear radiance to an 8-bit sRGB value, rounded to nearest.
SHEER_CPU_GPU inline uint8_t ToSrgb8(float v) { return uint8_t(LinearToSrgb(v) * 255.0f + 0.5f); }

// RGBA8 sRGB pixels of an image (alpha 255), for PNG files and window textures.
std::vector<uint8_t> ToRgba8(const Image& image);

void WritePng(const std::string& path, const Image& image);
void WritePngRgba8(const std::string& path, int width, int height, const std::vector<uint8_t>& rgba);
void WritePfm(const std::string& path, const Image& image);
Image ReadPfm(const std::string& path);
// Reads an 8-bit PNG and converts it back to linear RGB.
Image ReadPng(const std::string& path);

// Image comparison for tests and tools.
struct ImageDifference {
  double mean_abs = 0;       // mean absolute difference over all channels, in sRGB [0, 1]
  double max_abs = 0;        // largest absolute difference of one channel, in sRGB [0, 1]
  double fraction_over = 0;  // fraction of pixels with a channel differing by more than `threshold`
};
ImageDifference CompareSrgb(const Image& a, const Image& b, double threshold = 4.0 / 255.0);

}  // namespace sheer
