// FitGroundPlane on exact depth of a tilted road with a car on it: the RANSAC fit must find the
// road's plane and leave the car out, and refuse what is not a ground plane.

#include "groundmap/ground_plane.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>

#include "core/error.h"

namespace semap {
namespace {

PinholeCamera Camera() {
  return {.fx = 400, .fy = 400, .cx = 319.5, .cy = 100, .width = 640, .height = 240};
}

// Depth along the optical axis of the plane {X : n . X = h} at pixel (u, v); 0 where the ray
// misses it (above the horizon).
float PlaneDepth(const PinholeCamera& c, const Vec3& n, double h, int u, int v) {
  const Vec3 ray((u - c.cx) / c.fx, (v - c.cy) / c.fy, 1);
  const double along = n.dot(ray);
  return along > 1e-6 ? static_cast<float>(h / along) : 0.0F;
}

struct Scene {
  cv::Mat depth, mask;
};

// The road: the camera 1.5 m above it, the plane rolled by 3 degrees; the mask marks every
// pixel below the horizon as ground, but a "car" (a box of pixels at 7 m, 1.2 m above the road
// in places) is labelled road too, as a classifier's mistakes would be.
Scene TiltedRoadWithACar(const Vec3& normal, double height) {
  const PinholeCamera c = Camera();
  Scene s{cv::Mat::zeros(c.height, c.width, CV_32FC1), cv::Mat::zeros(c.height, c.width, CV_8UC1)};
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      const float z = PlaneDepth(c, normal, height, u, v);
      if (z <= 0) continue;
      s.depth.at<float>(v, u) = z;
      s.mask.at<uint8_t>(v, u) = 255;
    }
  }
  s.depth(cv::Rect(250, 110, 140, 60)).setTo(7.0F);
  return s;
}

TEST(FitGroundPlane, FindsTheRoadAndLeavesTheCarOut) {
  const Vec3 normal = Eigen::AngleAxisd(3 * M_PI / 180, Vec3::UnitZ()) * Vec3::UnitY();
  const Scene s = TiltedRoadWithACar(normal, 1.5);
  const std::optional<PlaneFit> fit = FitGroundPlane(s.depth, s.mask, Camera());
  ASSERT_TRUE(fit.has_value());
  // Exact depth: the least-squares refinement on the inliers recovers the plane to float
  // precision. Measured: height error 8e-10 m, the normal's angle below 1e-8 rad.
  EXPECT_NEAR(fit->plane.height, 1.5, 1e-6);
  EXPECT_NEAR(std::acos(std::min(1.0, fit->plane.normal.dot(normal))), 0.0, 1e-6);
  EXPECT_NEAR(fit->plane.normal.norm(), 1.0, 1e-9);
  // Every car point inside the 3-25 m band is an outlier: the inliers are the road's points.
  EXPECT_LT(fit->inliers, fit->candidates);
  const int car_points = (140 / 4) * (60 / 4);  // the fit samples every 4th row and column
  EXPECT_EQ(fit->candidates - fit->inliers, car_points);  // measured: 525 of 4,684
  // The same seed gives the same plane.
  const std::optional<PlaneFit> again = FitGroundPlane(s.depth, s.mask, Camera());
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(again->plane.height, fit->plane.height);
  EXPECT_EQ(again->inliers, fit->inliers);
}

TEST(FitGroundPlane, RefusesTooFewPointsASteepPlaneAndMismatchedSizes) {
  const Scene road = TiltedRoadWithACar(Vec3::UnitY(), 1.5);
  // Too few ground pixels: the mask keeps a 10 x 10 patch (25 samples).
  cv::Mat small = cv::Mat::zeros(road.mask.size(), CV_8UC1);
  small(cv::Rect(300, 200, 10, 10)).setTo(255);
  EXPECT_FALSE(FitGroundPlane(road.depth, small, Camera()).has_value());
  // A plane tilted 30 degrees (a wall-like slope): beyond max_tilt_deg 15.
  const Vec3 steep = Eigen::AngleAxisd(30 * M_PI / 180, Vec3::UnitX()) * Vec3::UnitY();
  const Scene slope = TiltedRoadWithACar(steep, 1.5);
  EXPECT_FALSE(FitGroundPlane(slope.depth, slope.mask, Camera()).has_value());
  // A camera 6 m up: beyond max_height_m 4.
  const Scene high = TiltedRoadWithACar(Vec3::UnitY(), 6.0);
  EXPECT_FALSE(FitGroundPlane(high.depth, high.mask, Camera()).has_value());
  EXPECT_THROW(FitGroundPlane(road.depth, cv::Mat::zeros(10, 10, CV_8UC1), Camera()), Error);
}

}  // namespace
}  // namespace semap
