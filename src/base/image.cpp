#include "base/image.h"

#include <stb_image.h>
#include <stb_image_write.h>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>

#include "base/error.h"

namespace sheer {

std::vector<uint8_t> ToRgba8(const Image& image) {
  std::vector<uint8_t> rgba(image.pixels.size() * 4);
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    const Vec3& p = image.pixels[i];
    rgba[4 * i + 0] = ToSrgb8(p.x);
    rgba[4 * i + 1] = ToSrgb8(p.y);
    rgba[4 * i + 2] = ToSrgb8(p.z);
    rgba[4 * i + 3] = 255;
  }
  return rgba;
}

void WritePngRgba8(const std::string& path, int width, int height, const std::vector<uint8_t>& rgba) {
  if (!stbi_write_png(path.c_str(), width, height, 4, rgba.data(), width * 4))
    throw Error(FileLoc{path}, "cannot write PNG");
}

void WritePng(const std::string& path, const Image& image) {
  WritePngRgba8(path, image.width, image.height, ToRgba8(image));
}

void WritePfm(const std::string& path, const Image& image) {
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "wb"), std::fclose);
  if (!f) throw Error(FileLoc{path}, "cannot open for writing");
  std::fprintf(f.get(), "PF\n%d %d\n-1\n", image.width, image.height);
  // PFM stores rows bottom to top.
  for (int y = image.height - 1; y >= 0; --y) {
    for (int x = 0; x < image.width; ++x) {
      const Vec3& p = image.At(x, y);
      float rgb[3] = {p.x, p.y, p.z};
      std::fwrite(rgb, sizeof(float), 3, f.get());
    }
  }
  if (std::ferror(f.get())) throw Error(FileLoc{path}, "write failed");
}

Image ReadPfm(const std::string& path) {
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "rb"), std::fclose);
  if (!f) throw Error(FileLoc{path}, "cannot open");
  char magic[3] = {};
  int w = 0, h = 0;
  float scale = 0;
  if (std::fscanf(f.get(), "%2s %d %d %f", magic, &w, &h, &scale) != 4 || std::strcmp(magic, "PF") != 0)
    throw Error(FileLoc{path, 1}, "not a colour PFM file");
  if (w <= 0 || h <= 0 || w > 65536 || h > 65536) throw Error(FileLoc{path, 2}, "bad PFM size");
  if (scale >= 0) throw Error(FileLoc{path, 3}, "big-endian PFM files are not supported");
  std::fgetc(f.get());
  Image image(w, h);
  for (int y = h - 1; y >= 0; --y) {
    for (int x = 0; x < w; ++x) {
      float rgb[3];
      if (std::fread(rgb, sizeof(float), 3, f.get()) != 3) throw Error(FileLoc{path}, "truncated PFM data");
      image.At(x, y) = Vec3(rgb[0], rgb[1], rgb[2]);
    }
  }
  return image;
}

Image ReadPng(const std::string& path) {
  int w = 0, h = 0, n = 0;
  std::unique_ptr<unsigned char, void (*)(void*)> data(stbi_load(path.c_str(), &w, &h, &n, 3), stbi_image_free);
  if (!data) throw Error(FileLoc{path}, std::string("cannot read image: ") + stbi_failure_reason());
  Image image(w, h);
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    const unsigned char* p = data.get() + 3 * i;
    image.pixels[i] = Vec3(SrgbToLinear(p[0] / 255.0f), SrgbToLinear(p[1] / 255.0f), SrgbToLinear(p[2] / 255.0f));
  }
  return image;
}

ImageDifference CompareSrgb(const Image& a, const Image& b, double threshold) {
  if (a.width != b.width || a.height != b.height)
    throw Error("images differ in size: " + std::to_string(a.width) + "x" + std::to_string(a.height) + " and " +
                std::to_string(b.width) + "x" + std::to_string(b.height));
  ImageDifference d;
  size_t over = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    double worst = 0;
    for (int c = 0; c < 3; ++c) {
      double diff = std::fabs(double(LinearToSrgb(a.pixels[i][c])) - double(LinearToSrgb(b.pixels[i][c])));
      d.mean_abs += diff;
      worst = std::fmax(worst, diff);
    }
    d.max_abs = std::fmax(d.max_abs, worst);
    if (worst > threshold) ++over;
  }
  if (!a.pixels.empty()) {
    d.mean_abs /= double(3 * a.pixels.size());
    d.fraction_over = double(over) / double(a.pixels.size());
  }
  return d;
}

}  // namespace sheer
