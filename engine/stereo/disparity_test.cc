#include "stereo/disparity.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "stereo/point_cloud.h"

namespace semap {
namespace {

// A random-texture image and its copy with right(x) = left(x + shift): a fronto-parallel plane
// at disparity `shift` (with sub-pixel shift by resampling).
std::pair<cv::Mat, cv::Mat> ShiftedPair(double shift) {
  cv::Mat texture(200, 300, CV_8UC1);
  cv::RNG rng(7);
  rng.fill(texture, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(texture, texture, cv::Size(3, 3), 0.8);
  cv::Mat right;
  const cv::Mat shift_map = (cv::Mat_<double>(2, 3) << 1, 0, shift, 0, 1, 0);
  cv::warpAffine(texture, right, shift_map, texture.size(), cv::INTER_CUBIC | cv::WARP_INVERSE_MAP,
                 cv::BORDER_REFLECT);
  return {texture, right};
}

// Mean |error| of ComputeSgbm on a shifted pair, away from the borders (the left
// num_disparities columns cannot be matched); -1 when fewer than 95 % of the pixels are valid.
double MeanShiftError(double shift, StereoOptions::Subpixel subpixel) {
  StereoOptions options;
  options.num_disparities = 32;
  options.subpixel = subpixel;
  const auto [left, right] = ShiftedPair(shift);
  const cv::Mat inner = ComputeSgbm(left, right, options)(cv::Rect(40, 10, 250, 180));
  int valid = 0;
  double error_sum = 0;
  for (int r = 0; r < inner.rows; ++r) {
    for (int c = 0; c < inner.cols; ++c) {
      const float v = inner.at<float>(r, c);
      if (v < 0) continue;
      ++valid;
      error_sum += std::abs(v - shift);
    }
  }
  return valid > 0.95 * static_cast<double>(inner.total()) ? error_sum / valid : -1;
}

TEST(Disparity, RecoversAConstantSubPixelShift) {
  using Subpixel = StereoOptions::Subpixel;
  double parabola_sum = 0, equiangular_sum = 0;
  for (double shift : {7.0, 12.125, 12.25, 12.375, 20.5, 20.75}) {
    const double parabola = MeanShiftError(shift, Subpixel::kParabola);
    const double equiangular = MeanShiftError(shift, Subpixel::kEquiangular);
    std::printf("shift %.3f: mean error parabola %.3f px, equiangular %.3f px\n", shift, parabola,
                equiangular);
    ASSERT_GE(parabola, 0) << shift;
    ASSERT_GE(equiangular, 0) << shift;
    EXPECT_LT(parabola, 0.25) << shift;
    EXPECT_LT(equiangular, 0.25) << shift;
    // Measured 0.32-0.51 of the parabola's error at quarter and half pixels; equal (0.002 and
    // 0.004 px) at an integer shift, 0.037 against 0.044 px at an eighth.
    if (shift - std::floor(shift) >= 0.25) {
      EXPECT_LT(equiangular, 0.7 * parabola) << shift;
    }
    parabola_sum += parabola;
    equiangular_sum += equiangular;
  }
  // The parabola pulls sub-pixel estimates towards integers (0.10 px at a quarter pixel, 0.16
  // at a half); the equiangular reading of the same costs halves that (measured 0.48 overall).
  EXPECT_LT(equiangular_sum, 0.6 * parabola_sum);
}

TEST(Disparity, DepthUsesBaselineTimesFocal) {
  StereoRig rig;
  rig.left = {.fx = 700, .fy = 700, .cx = 1, .cy = 1, .width = 3, .height = 1};
  rig.baseline_m = 0.5;
  StereoOptions options;
  options.max_depth_m = 100;
  cv::Mat d = (cv::Mat_<float>(1, 3) << 35.0f, -1.0f, 1.0f);
  const cv::Mat z = DepthFromDisparity(d, rig, options);
  EXPECT_FLOAT_EQ(z.at<float>(0), 10.0f);
  EXPECT_EQ(z.at<float>(1), 0.0f);  // invalid disparity
  EXPECT_EQ(z.at<float>(2), 0.0f);  // 350 m: beyond max_depth_m
}

TEST(Disparity, OptionsCheckExplains) {
  StereoOptions options;
  options.num_disparities = 100;
  EXPECT_THROW(options.Check(), Error);
  options = {};
  options.block_size = 4;
  EXPECT_THROW(options.Check(), Error);
  options = {};
  options.max_depth_m = 0.5;
  EXPECT_THROW(options.Check(), Error);
  EXPECT_NO_THROW(StereoOptions{}.Check());
}

TEST(PointCloud, BackProjectsAndProjectsScans) {
  PinholeCamera camera{.fx = 100, .fy = 100, .cx = 2, .cy = 2, .width = 5, .height = 5};
  cv::Mat depth(5, 5, CV_32FC1, cv::Scalar(0));
  depth.at<float>(4, 3) = 2.0f;
  Pose world_from_cam = Pose::Identity();
  world_from_cam.translation() = Vec3(0, 0, 1);
  const PointCloud cloud = DepthToPointCloud(depth, cv::Mat(), camera, world_from_cam);
  ASSERT_EQ(cloud.points.size(), 1u);
  EXPECT_TRUE(cloud.points[0].isApprox(Eigen::Vector3f(0.02f, 0.04f, 3.0f)));
  // The inverse: a scan point seen by the camera lands on the same pixel with the same depth.
  const std::vector<Eigen::Vector4f> scan = {{0.02f, 0.04f, 2.0f, 1.0f}, {0, 0, -1, 1}};
  const cv::Mat sparse = DepthFromScan(scan, Pose::Identity(), camera);
  EXPECT_FLOAT_EQ(sparse.at<float>(4, 3), 2.0f);
  EXPECT_EQ(cv::countNonZero(sparse), 1);
}

}  // namespace
}  // namespace semap
