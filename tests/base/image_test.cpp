#include <gtest/gtest.h>

#include "base/error.h"
#include "base/image.h"
#include "test_support.h"

namespace sheer {
namespace {

TEST(Image, SrgbRoundTripsEvery8BitValue) {
  for (int i = 0; i < 256; ++i) EXPECT_EQ(ToSrgb8(SrgbToLinear(i / 255.0f)), i);
}

TEST(Image, SrgbKnownValues) {
  EXPECT_EQ(ToSrgb8(0.0f), 0);
  EXPECT_EQ(ToSrgb8(1.0f), 255);
  EXPECT_EQ(ToSrgb8(0.2159f), 128);  // sRGB 128 is linear 0.2159
  EXPECT_EQ(ToSrgb8(7.0f), 255);     // clamped
  EXPECT_EQ(ToSrgb8(-1.0f), 0);
}

TEST(Image, PfmRoundTripIsExact) {
  Image a(5, 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x) a.At(x, y) = Vec3(x * 0.37f, y * 1.5f, 10.0f + x * y);
  std::string path = test::TempDir() + "/a.pfm";
  WritePfm(path, a);
  Image b = ReadPfm(path);
  ASSERT_EQ(b.width, 5);
  ASSERT_EQ(b.height, 3);
  for (size_t i = 0; i < a.pixels.size(); ++i) EXPECT_EQ(a.pixels[i], b.pixels[i]);
}

TEST(Image, PngRoundTripWithinQuantisation) {
  Image a(4, 4);
  for (size_t i = 0; i < a.pixels.size(); ++i) a.pixels[i] = Vec3(i / 16.0f, 0.5f, 1.0f - i / 16.0f);
  std::string path = test::TempDir() + "/a.png";
  WritePng(path, a);
  ImageDifference d = CompareSrgb(a, ReadPng(path));
  EXPECT_LE(d.max_abs, 0.5 / 255.0 + 1e-6);
}

TEST(Image, TruncatedPfmIsAnErrorNamingTheFile) {
  std::string path = test::WriteFile(test::TempDir() + "/bad.pfm", "PF\n4 4\n-1\n0123");
  try {
    ReadPfm(path);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.pfm"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sheer
