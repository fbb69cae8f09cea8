#include <gtest/gtest.h>

#include "viewer/fly_camera.h"

namespace sheer {
namespace {

Camera TestCamera() {
  Camera c;
  c.position = Vec3(0, 1, 4);
  c.target = Vec3(0, 1, 0);
  c.up = Vec3(0, 1, 0);
  c.fov_y = 60;
  return c;
}

TEST(FlyCamera, ForwardMovesTowardTheTargetAndKeepsTheViewDirection) {
  Camera c = TestCamera();
  MoveCamera(&c, 1.0f, 0, 0);
  EXPECT_NEAR(c.position.z, 3.0f, 1e-6f);
  EXPECT_NEAR(c.target.z, -1.0f, 1e-6f);
  MoveCamera(&c, 0, 2.0f, 0);  // right of a camera looking down -z is +x
  EXPECT_NEAR(c.position.x, 2.0f, 1e-6f);
  MoveCamera(&c, 0, 0, 0.5f);
  EXPECT_NEAR(c.position.y, 1.5f, 1e-6f);
  EXPECT_NEAR(Length(c.target - c.position), 4.0f, 1e-5f);
}

TEST(FlyCamera, YawTurnsLeftAndPitchStopsShortOfStraightUp) {
  Camera c = TestCamera();
  TurnCamera(&c, 0.5f * kPi, 0);
  Vec3 f = Normalize(c.target - c.position);
  EXPECT_NEAR(f.x, -1.0f, 1e-5f);  // looking down -z, a left turn looks down -x
  EXPECT_NEAR(Length(c.target - c.position), 4.0f, 1e-4f);
  TurnCamera(&c, 0, 10.0f);
  f = Normalize(c.target - c.position);
  EXPECT_GT(f.y, 0.99f);
  EXPECT_LT(f.y, 1.0f);
  EXPECT_TRUE(IsFinite(CameraRay(c, 8, 8, 3, 3).d));
}

TEST(FlyCamera, CameraRayThroughTheCentreIsTheViewDirectionAndCornersSpanTheFov) {
  Camera c = TestCamera();
  Ray centre = CameraRay(c, 9, 9, 4, 4);
  EXPECT_NEAR(centre.d.z, -1.0f, 1e-6f);
  // The top edge of the image is fov_y / 2 above the view direction.
  Ray top = CameraRay(c, 9, 9, 4, -0.5f);
  EXPECT_NEAR(std::atan2(top.d.y, -top.d.z), 30.0f * kPi / 180.0f, 1e-5f);
  Ray left = CameraRay(c, 18, 9, -0.5f, 4);
  EXPECT_LT(left.d.x, 0.0f);  // row 0 is the top, column 0 the left
  EXPECT_NEAR(-left.d.x / -left.d.z, 2.0f * std::tan(30.0f * kPi / 180.0f), 1e-5f);
}

TEST(FlyCamera, FitAspectKeepsTheImageAspectCentred) {
  Viewport wide = FitAspect({0, 0, 800, 400}, 320, 320);
  EXPECT_EQ(wide.width, 400);
  EXPECT_EQ(wide.height, 400);
  EXPECT_EQ(wide.x, 200);
  EXPECT_EQ(wide.y, 0);
  Viewport tall = FitAspect({100, 0, 300, 900}, 640, 320);
  EXPECT_EQ(tall.width, 300);
  EXPECT_EQ(tall.height, 150);
  EXPECT_EQ(tall.x, 100);
  EXPECT_EQ(tall.y, 375);
  Viewport exact = FitAspect({0, 0, 64, 48}, 64, 48);
  EXPECT_EQ(exact.width, 64);
  EXPECT_EQ(exact.height, 48);
}

}  // namespace
}  // namespace sheer
