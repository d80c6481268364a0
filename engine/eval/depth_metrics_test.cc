#include "eval/depth_metrics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace semap {
namespace {

TEST(DisparityEvaluator, CountsBadPixelsAndIgnoresUnknownTruth) {
  const cv::Mat truth = (cv::Mat_<float>(1, 5) << 10, 10, 10, INFINITY, 10);
  const cv::Mat estimate = (cv::Mat_<float>(1, 5) << 10.5f, 13, -1, 3, 15);
  DisparityEvaluator e;
  e.Add(estimate, truth);
  const DisparityMetrics m = e.Result();
  EXPECT_EQ(m.known, 4);
  EXPECT_EQ(m.estimated, 3);
  EXPECT_DOUBLE_EQ(m.bad_2_pct, 75.0);  // 3 px, invalid, 5 px
  EXPECT_DOUBLE_EQ(m.bad_4_pct, 50.0);  // invalid, 5 px
  EXPECT_NEAR(m.bad_2_valid_pct, 200.0 / 3, 1e-9);
  EXPECT_NEAR(m.mae_px, (0.5 + 3 + 5) / 3, 1e-9);
  EXPECT_NEAR(m.bad_0_5_valid_pct, 200.0 / 3, 1e-9);  // 0.5 px is not above 0.5
  EXPECT_NEAR(m.bad_1_valid_pct, 200.0 / 3, 1e-9);
  EXPECT_NEAR(m.median_abs_error_px, 3.0, 0.0051);  // of 0.5, 3, 5: a bin's upper edge
}

TEST(DepthEvaluator, BandsAndQuantiles) {
  DepthEvaluator e({0, 10, 20}, /*baseline_focal=*/100);
  cv::Mat truth(1, 100, CV_32FC1), estimate(1, 100, CV_32FC1);
  for (int i = 0; i < 100; ++i) {
    truth.at<float>(i) = i < 50 ? 5.0f : 15.0f;
    estimate.at<float>(i) = truth.at<float>(i) * (1.0f + 0.001f * (i % 50));  // 0 .. 4.9 %
  }
  estimate.at<float>(0) = 0;  // invalid
  e.Add(estimate, truth);
  const auto bands = e.Bands();
  ASSERT_EQ(bands.size(), 2u);
  EXPECT_EQ(bands[0].pixels, 50);
  EXPECT_EQ(bands[0].valid, 49);
  EXPECT_NEAR(bands[1].median_rel_error_pct, 2.45, 0.1);  // histogram bin width 0.05 %
  EXPECT_NEAR(bands[1].p90_rel_error_pct, 4.45, 0.1);
  // Disparity at 5 m is 20 px; 4.9 % depth error is < 1 px: no bad pixels with the 2 px rule.
  EXPECT_EQ(bands[0].bad_pct, 0);
  EXPECT_EQ(e.Overall().pixels, 100);
}

}  // namespace
}  // namespace semap
