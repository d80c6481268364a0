#include "ui/workspace/view_camera.h"

#include <gtest/gtest.h>

#include <cmath>

#include "testing.h"

namespace semap::ui {
namespace {

using semap::testing::ErrorOf;

TEST(ViewCameraTest, FileRoundTripsExactly) {
  semap::testing::ScratchDir dir;
  ViewCamera camera;
  camera.position = {1.5, -2.25, 3.125};
  camera.focal_point = {0.1, 0.2, 0.3};
  camera.view_up = {0, -1, 0};
  camera.view_angle_deg = 33.3;
  WriteViewCamera(dir / "camera.json", camera);
  const ViewCamera read = ReadViewCamera(dir / "camera.json");
  EXPECT_EQ(read.position, camera.position);  // JSON keeps doubles exactly (17 digits)
  EXPECT_EQ(read.focal_point, camera.focal_point);
  EXPECT_EQ(read.view_up, camera.view_up);
  EXPECT_EQ(read.view_angle_deg, camera.view_angle_deg);
  EXPECT_EQ(read.parallel_scale_m, 0);
  camera.parallel_scale_m = 12.5;
  WriteViewCamera(dir / "ortho.json", camera);
  EXPECT_EQ(ReadViewCamera(dir / "ortho.json").parallel_scale_m, 12.5);
}

TEST(ViewCameraTest, TopDownCameraLooksDownWithNorthUpAndEastRight) {
  const ViewCamera camera = TopDownCamera(3, 40, 1.65, 20);
  EXPECT_NO_THROW(camera.Check("top"));
  const Vec3 direction = (camera.focal_point - camera.position).normalized();
  EXPECT_TRUE(direction.isApprox(Vec3(0, 1, 0)));  // KITTI's y points down
  EXPECT_EQ(camera.focal_point, Vec3(3, 1.65, 40));
  EXPECT_EQ(camera.view_up, Vec3(0, 0, 1));
  // Screen right is direction x up (VTK's convention): east, as in map.png's columns.
  EXPECT_TRUE(direction.cross(camera.view_up).isApprox(Vec3(1, 0, 0)));
  EXPECT_EQ(camera.parallel_scale_m, 20);
  ViewCamera bad = camera;
  bad.parallel_scale_m = -1;
  EXPECT_NE(ErrorOf([&] { bad.Check("cam.json"); }).find("parallel_scale_m"), std::string::npos);
}

TEST(ViewCameraTest, AngleIsOptional) {
  const ViewCamera camera = ViewCameraFromJson(
      R"({"format": "semap-camera", "version": 1, "position": [0, 0, -5],
          "focal_point": [0, 0, 0], "view_up": [0, -1, 0]})",
      "cam.json");
  EXPECT_EQ(camera.view_angle_deg, ViewCamera().view_angle_deg);
}

TEST(ViewCameraTest, BadFilesAreErrorsNamingTheFileAndProblem) {
  const auto error = [](const std::string& text) {
    return ErrorOf([&] { ViewCameraFromJson(text, "cam.json"); });
  };
  EXPECT_NE(error("{").find("cam.json: not valid JSON"), std::string::npos);
  EXPECT_NE(error(R"({"format": "x"})").find("not a camera file"), std::string::npos);
  // Values of the wrong JSON type are the same error, not a leaked type_error (exit 3).
  for (const char* text : {R"({"format": 5})", R"({"format": null})", "[]", "5"}) {
    EXPECT_NE(error(text).find("cam.json: not a camera file"), std::string::npos) << text;
  }
  EXPECT_NE(error(R"({"format": "semap-camera", "version": "1"})").find("version \"1\""),
            std::string::npos);
  EXPECT_NE(error(R"({"format": "semap-camera", "version": 2})").find("version 2"),
            std::string::npos);
  const std::string head = R"({"format": "semap-camera", "version": 1, )";
  EXPECT_NE(error(head + R"("position": [0, 0], "focal_point": [0, 0, 1], "view_up": [0, 1, 0]})")
                .find("\"position\" must be an array of 3 numbers"),
            std::string::npos);
  EXPECT_NE(error(head + R"("focal_point": [0, 0, 1], "view_up": [0, 1, 0]})")
                .find("missing \"position\""),
            std::string::npos);
  EXPECT_NE(
      error(head + R"("position": [0, 0, 1], "focal_point": [0, 0, 1], "view_up": [0, 1, 0]})")
          .find("coincide"),
      std::string::npos);
  EXPECT_NE(
      error(head + R"("position": [0, 0, 0], "focal_point": [0, 0, 1], "view_up": [0, 0, 2]})")
          .find("parallel"),
      std::string::npos);
  EXPECT_NE(error(head + R"("position": [0, 0, 0], "focal_point": [0, 0, 1], "view_up": [0, 1, 0],
                            "view_angle_deg": 180})")
                .find("view_angle_deg"),
            std::string::npos);
}

TEST(ViewCameraTest, ChaseCameraSitsBehindAndAboveLookingAlongTheHeading) {
  Pose pose = Pose::Identity();  // KITTI camera: z forward, y down
  pose.translation() = Vec3(5, -1.65, 20);
  const ViewCamera camera = ChaseCamera(pose, 12, 6);
  EXPECT_TRUE(camera.position.isApprox(Vec3(5, -7.65, 8)));
  EXPECT_GT(camera.focal_point.z(), pose.translation().z());  // looks ahead of the vehicle
  EXPECT_TRUE(camera.view_up.isApprox(Vec3(0, -1, 0)));       // up is -y
  camera.Check("chase");
}

TEST(ViewCameraTest, FirstPersonCameraHasTheImagesVerticalFieldOfView) {
  PinholeCamera k;
  k.fx = k.fy = 718.856;
  k.height = 376;
  const ViewCamera camera = FirstPersonCamera(Pose::Identity(), k);
  EXPECT_NEAR(camera.view_angle_deg, 29.3, 0.05);  // 2 atan(188 / 718.856)
  EXPECT_TRUE((camera.focal_point - camera.position).normalized().isApprox(Vec3(0, 0, 1)));
}

TEST(ViewCameraTest, CameraPathVisitsEveryStepthFrame) {
  EXPECT_EQ(CameraPathFrames(7, 3), (std::vector<int>{0, 3, 6}));
  EXPECT_EQ(CameraPathFrames(0, 1), std::vector<int>{});
  EXPECT_NE(ErrorOf([] { CameraPathFrames(5, 0); }).find("--step"), std::string::npos);
}

// Issue 23: a vertical drag left the street edge-on. The turntable keeps the view's up on the
// world's up whatever the drags, stops short of the poles and keeps the distance.
TEST(ViewCameraTest, TheTurntableKeepsTheRoadsUp) {
  ViewCamera camera;
  camera.position = {0, -10, -20};
  camera.focal_point = {0, 0, 10};
  const double distance = (camera.position - camera.focal_point).norm();
  for (int i = 0; i < 200; ++i) {
    camera = Turntable(camera, 7.0, i < 100 ? 3.0 : -4.0);  // round and round, up then down
    EXPECT_NEAR((camera.position - camera.focal_point).norm(), distance, 1e-6 * distance);
    const Vec3 forward = (camera.focal_point - camera.position).normalized();
    EXPECT_NEAR(camera.view_up.dot(forward), 0, 1e-9);  // orthogonal
    EXPECT_GT(camera.view_up.dot(WorldUp()), 0.08);     // never tipped over: >= sin 5 deg
    // The view's right stays horizontal: no roll.
    EXPECT_NEAR(forward.cross(camera.view_up).dot(WorldUp()), 0, 1e-9);
  }
  // 100 steps of 3 degrees looking down end at the 5-degree stop above the focal point.
  ViewCamera top = camera;
  for (int i = 0; i < 100; ++i) top = Turntable(top, 0, 3.0);
  const Vec3 offset = (top.position - top.focal_point).normalized();
  EXPECT_NEAR(std::acos(offset.dot(WorldUp())) * 180 / M_PI, 5.0, 1e-6);
  // Azimuth alone keeps the height above the focal point.
  const ViewCamera turned = Turntable(camera, 90, 0);
  EXPECT_NEAR((turned.position - turned.focal_point).dot(WorldUp()),
              (camera.position - camera.focal_point).dot(WorldUp()), 1e-9);
}

// First person: the eye stays put and the focal point swings about it; dragging up looks up.
TEST(ViewCameraTest, LookingAroundKeepsTheEyeAndTheHorizon) {
  ViewCamera camera;
  camera.position = {2, -1.6, 5};
  camera.focal_point = {2, -1.6, 25};  // level, looking north
  const ViewCamera up = LookAround(camera, 0, 10);
  EXPECT_EQ(up.position, camera.position);
  EXPECT_NEAR((up.focal_point - up.position).norm(), 20, 1e-9);
  const Vec3 forward = (up.focal_point - up.position).normalized();
  EXPECT_NEAR(std::asin(forward.dot(WorldUp())) * 180 / M_PI, 10, 1e-6);  // 10 degrees up
  EXPECT_NEAR(forward.cross(up.view_up).dot(WorldUp()), 0, 1e-9);         // no roll
  // A quarter turn about the vertical looks east or west, still level.
  const ViewCamera side = LookAround(camera, 90, 0);
  const Vec3 side_forward = (side.focal_point - side.position).normalized();
  EXPECT_NEAR(std::abs(side_forward.x()), 1, 1e-9);
  EXPECT_NEAR(side_forward.dot(WorldUp()), 0, 1e-9);
  // Looking up stops 5 degrees short of straight up.
  ViewCamera sky = camera;
  for (int i = 0; i < 40; ++i) sky = LookAround(sky, 0, 5);
  EXPECT_NEAR(std::acos((sky.focal_point - sky.position).normalized().dot(WorldUp())) * 180 / M_PI,
              5, 1e-6);
}

TEST(ViewCameraTest, FlyingMovesTheEyeAndTheFocalPointTogether) {
  ViewCamera camera;
  camera.position = {0, -2, 0};
  camera.focal_point = {0, -2, 10};  // north, KITTI's +z
  camera.view_up = WorldUp();
  const ViewCamera ahead = Fly(camera, 3, 0, 0);
  EXPECT_TRUE(ahead.position.isApprox(Vec3(0, -2, 3)));
  EXPECT_TRUE((ahead.focal_point - ahead.position).isApprox(camera.focal_point - camera.position));
  // Right of a camera looking north with up = -y is east, +x in KITTI's frame (x right).
  EXPECT_TRUE(Fly(camera, 0, 2, 0).position.isApprox(Vec3(2, -2, 0)));
  // Up is the world's up, whatever the view's tilt.
  EXPECT_TRUE(Fly(camera, 0, 0, 1).position.isApprox(Vec3(0, -3, 0)));
  EXPECT_NEAR(FlyStep(camera), 1.0, 1e-12);  // a tenth of the 10 m to the focal point
  camera.focal_point = camera.position + Vec3(0, 0, 1e4);
  EXPECT_EQ(FlyStep(camera), 20.0);
}

}  // namespace
}  // namespace semap::ui
