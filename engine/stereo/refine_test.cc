#include "stereo/refine.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "core/error.h"

namespace semap {
namespace {

// A 120x60 grey image: random texture on the left half, flat grey on the right half.
cv::Mat HalfTextured() {
  cv::Mat image(60, 120, CV_8UC1, cv::Scalar(128));
  cv::RNG rng(5);
  cv::Mat left_half = image.colRange(0, 60);
  rng.fill(left_half, cv::RNG::UNIFORM, 0, 255);
  return image;
}

TEST(RefineDisparity, ConfidenceFollowsTextureAndDepthEdges) {
  const cv::Mat image = HalfTextured();
  // Disparity 20 everywhere, but 30 on the columns 20..39 (a foreground object inside the
  // textured half), and one invalid pixel.
  cv::Mat disparity(image.size(), CV_32FC1, cv::Scalar(20.0F));
  disparity.colRange(20, 40).setTo(30.0F);
  disparity.at<float>(30, 10) = -1.0F;
  const RefinedDisparity r = RefineDisparity(image, disparity, 5, {});
  const auto c = [&](int x, int y) { return r.confidence.at<float>(y, x); };
  // Textured and flat in disparity: the mean |dI/dx| of uniform noise is about 85 grey levels,
  // far above texture_grey, so the confidence is 1 to float precision.
  EXPECT_GT(c(50, 30), 0.999F);
  EXPECT_EQ(c(10, 30), 0.0F);  // invalid
  // 2 px from the depth edge at x = 20 the 5x5 window spans 10 px of disparity: exp(-25).
  EXPECT_LT(c(19, 30), 1e-6F);
  EXPECT_LT(c(21, 30), 1e-6F);
  EXPECT_GT(c(30, 30), 0.999F);  // inside the object, 10 px from its edges
  // The flat half: |dI/dx| = 0, texture confidence 0 (the columns next to the texture see it).
  EXPECT_EQ(c(100, 30), 0.0F);
  // Thresholding invalidates what is below min_confidence, and nothing else.
  DisparityRefineOptions strict;
  strict.min_confidence = 0.5F;
  const RefinedDisparity s = RefineDisparity(image, disparity, 5, strict);
  EXPECT_EQ(s.disparity.at<float>(30, 100), -1.0F);
  EXPECT_EQ(s.disparity.at<float>(30, 19), -1.0F);
  EXPECT_EQ(s.disparity.at<float>(30, 50), 20.0F);
  EXPECT_EQ(cv::countNonZero(s.confidence > 0), cv::countNonZero(s.disparity >= 0));
}

TEST(RefineDisparity, FillTakesTheFartherSideOfEachGap) {
  const cv::Mat image = HalfTextured();
  cv::Mat disparity(image.size(), CV_32FC1, cv::Scalar(-1.0F));
  // Row 10: 30 | gap | 12 -> the gap takes 12; row 20: gap at the left border, then 25;
  // row 30 stays invalid (nothing to fill from).
  disparity.at<float>(10, 5) = 30.0F;
  disparity.at<float>(10, 9) = 12.0F;
  disparity.at<float>(20, 3) = 25.0F;
  DisparityRefineOptions options;
  options.fill = true;
  const RefinedDisparity r = RefineDisparity(image, disparity, 5, options);
  for (int x = 6; x < 9; ++x) EXPECT_EQ(r.disparity.at<float>(10, x), 12.0F) << x;
  EXPECT_EQ(r.disparity.at<float>(10, 2), 30.0F);    // left border: the only side
  EXPECT_EQ(r.disparity.at<float>(10, 100), 12.0F);  // right border
  for (int x = 0; x < 3; ++x) EXPECT_EQ(r.disparity.at<float>(20, x), 25.0F);
  EXPECT_EQ(cv::countNonZero(r.disparity.row(30) >= 0), 0);
  // The fill is marked: filled pixels have confidence 0.
  EXPECT_EQ(r.confidence.at<float>(10, 7), 0.0F);
}

TEST(RefineDisparity, DepthSigmaGrowsWithDepthSquaredAndFallingConfidence) {
  StereoRig rig;
  rig.left = {.fx = 700, .fy = 700, .cx = 1, .cy = 0, .width = 3, .height = 1};
  rig.baseline_m = 0.5;
  const cv::Mat depth = (cv::Mat_<float>(1, 3) << 10.0F, 10.0F, 20.0F);
  const cv::Mat confidence = (cv::Mat_<float>(1, 3) << 1.0F, 0.0F, 1.0F);
  DisparityRefineOptions options;  // sigma_d 0.3 px, floor 0.05
  const cv::Mat sigma = DepthSigma(depth, confidence, rig, options);
  EXPECT_FLOAT_EQ(sigma.at<float>(0), 100.0F * 0.3F / 350.0F);
  EXPECT_FLOAT_EQ(sigma.at<float>(1), 100.0F * 0.3F / 0.05F / 350.0F);
  EXPECT_FLOAT_EQ(sigma.at<float>(2), 4.0F * sigma.at<float>(0));
}

TEST(RefineDisparity, RejectsBadOptionsAndSizes) {
  const cv::Mat image = HalfTextured();
  const cv::Mat disparity(image.size(), CV_32FC1, cv::Scalar(20.0F));
  DisparityRefineOptions options;
  options.min_confidence = 1.0F;
  EXPECT_THROW(RefineDisparity(image, disparity, 5, options), Error);
  options = {};
  options.range_px = 0.0;
  EXPECT_THROW(RefineDisparity(image, disparity, 5, options), Error);
  EXPECT_THROW(RefineDisparity(image, disparity.colRange(0, 50).clone(), 5, {}), Error);
}

}  // namespace
}  // namespace semap
