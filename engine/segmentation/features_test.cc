#include "segmentation/features.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace semap {
namespace {

cv::Mat TestImage() {
  cv::Mat img(60, 80, CV_8UC3);
  cv::randu(img, cv::Scalar::all(0), cv::Scalar::all(255));
  cv::GaussianBlur(img, img, cv::Size(0, 0), 2);
  cv::rectangle(img, {10, 10}, {40, 30}, cv::Scalar(20, 200, 40), cv::FILLED);
  return img;
}

TEST(Features, FilterBankHasSeventeenChannels) {
  const cv::Mat r = ComputeFilterResponses(TestImage());
  EXPECT_EQ(r.type(), CV_32FC(kNumFilters));
  EXPECT_EQ(r.size(), cv::Size(80, 60));
}

TEST(Features, DeterministicAndOfTheDocumentedLayout) {
  const cv::Mat img = TestImage();
  const cv::Mat r = ComputeFilterResponses(img);
  const cv::Mat samples = r.reshape(1, r.rows * r.cols).clone();
  const TextonDictionary a = TextonDictionary::Learn(samples, 8, 3);
  const TextonDictionary b = TextonDictionary::Learn(samples, 8, 3);
  EXPECT_EQ(a.centres(), b.centres());
  const FeatureStack f1 = ComputeFeatures(img, a, 4, nullptr);
  const FeatureStack f2 = ComputeFeatures(img, a, 4, nullptr);
  EXPECT_EQ(f1.point, f2.point);
  EXPECT_EQ(f1.context.sums, f2.context.sums);

  EXPECT_EQ(f1.point_channels, kNumPointChannelsNoDepth);
  EXPECT_EQ(f1.context.channels, NumContextChannels(8, false));
  EXPECT_EQ(f1.context.grid_w, 20);
  EXPECT_EQ(f1.context.grid_h, 15);
  // Point channels: filter responses first, then the normalised location.
  const float* p = f1.PointAt(40, 30);
  EXPECT_EQ(p[0], r.ptr<float>(30)[40 * kNumFilters]);
  EXPECT_FLOAT_EQ(p[kPointLocationX], 0.5F);
  EXPECT_FLOAT_EQ(p[kPointLocationY], 0.5F);
  // Texton channels of any cell are fractions that sum to 1; the whole-image sum of the texton
  // channels is the number of cells.
  float texton_sum = 0;
  for (int c = 0; c < 8; ++c) texton_sum += f1.context.RectMean(c, 2, 3, 3, 4);
  EXPECT_NEAR(texton_sum, 1.0F, 1e-5);
  // The L channel of the rectangle (the green box, L about 70) is its mean lightness.
  const float l_mean = f1.context.RectMean(8, 3, 3, 10, 7);
  cv::Mat lab;
  cv::Mat px(1, 1, CV_32FC3, cv::Scalar(20 / 255.0, 200 / 255.0, 40 / 255.0));
  cv::cvtColor(px, lab, cv::COLOR_BGR2Lab);
  EXPECT_NEAR(l_mean, lab.at<cv::Vec3f>(0, 0)[0], 1.0);
}

TEST(Features, TextonsAreNearestCentres) {
  const cv::Mat r = ComputeFilterResponses(TestImage());
  const cv::Mat samples = r.reshape(1, r.rows * r.cols).clone();
  const TextonDictionary t = TextonDictionary::Learn(samples, 6, 1);
  const cv::Mat ids = t.Assign(r);
  for (int i = 0; i < samples.rows; i += 37) {
    double best = 1e30;
    int best_k = -1;
    for (int k = 0; k < t.size(); ++k) {
      double d = 0;
      for (int c = 0; c < kNumFilters; ++c) {
        const double w = (samples.at<float>(i, c) - t.mean()[c]) * t.inv_std()[c] -
                         t.centres()[k * kNumFilters + c];
        d += w * w;
      }
      if (d < best) best = d, best_k = k;
    }
    EXPECT_EQ(ids.at<uint8_t>(i / r.cols, i % r.cols), best_k);
  }
}

TEST(Features, DepthCuesOfALevelRoad) {
  // A flat road 1.65 m below the camera: height 0, normal vertical.
  PinholeCamera cam{500, 500, 40, 30, 80, 60};
  DepthCues cues;
  cues.camera = cam;
  cues.depth_m = cv::Mat(60, 80, CV_32F, cv::Scalar(0));
  for (int y = 31; y < 60; ++y) {
    cues.depth_m.row(y).setTo(1.65 * cam.fy / (y - cam.cy));
  }
  const cv::Mat c = ComputeDepthCues(cues, {80, 60});
  const cv::Vec3f v = c.at<cv::Vec3f>(45, 40);
  EXPECT_NEAR(v[1], 0.0, 1e-4);
  EXPECT_NEAR(v[2], 1.0, 1e-4);
  EXPECT_EQ(c.at<cv::Vec3f>(10, 40), cv::Vec3f(0, 0, 0));  // no depth above the horizon
  cues.depth_m = cv::Mat(10, 10, CV_32F);
  EXPECT_THROW(ComputeDepthCues(cues, {80, 60}), Error);
}

}  // namespace
}  // namespace semap
