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
  const cv::Mat r = ComputeFilterResponses(TestImage(), true);
  EXPECT_EQ(r.type(), CV_32FC(kNumFilters));
  EXPECT_EQ(r.size(), cv::Size(80, 60));
}

TEST(Features, DeterministicAndOfTheDocumentedLayout) {
  const cv::Mat img = TestImage();
  const cv::Mat samples = ComputeFilterResponses(img, true).reshape(1, img.rows * img.cols).clone();
  const TextonDictionary a = TextonDictionary::Learn(samples, 8, 3);
  const TextonDictionary b = TextonDictionary::Learn(samples, 8, 3);
  EXPECT_EQ(a.centres(), b.centres());
  PixelFeatureOptions raw;  // absolute colour, so that the L channel can be checked below
  raw.normalise = false;
  const cv::Mat r = ComputeFilterResponses(img, false);
  const FeatureStack f1 = ComputeFeatures(img, a, raw, nullptr);
  const FeatureStack f2 = ComputeFeatures(img, a, raw, nullptr);
  EXPECT_EQ(f1.point, f2.point);
  EXPECT_EQ(f1.context.sums, f2.context.sums);

  EXPECT_EQ(f1.point_channels, kNumPointChannelsNoDepth);
  EXPECT_EQ(f1.context.channels, NumContextChannels(8, raw, false));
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

TEST(Features, NormalisationUndoesExposureAndColourCast) {
  // The same scene under a darker, bluer light (dusk): 0.55 of the brightness, +25 blue.
  const cv::Mat day = TestImage();
  cv::Mat dusk;
  day.convertTo(dusk, CV_8UC3, 0.55);
  cv::add(dusk, cv::Scalar(25, 0, 0), dusk);
  auto colour_gap = [&](bool normalise) {
    const cv::Mat a = ComputeFilterResponses(day, normalise);
    const cv::Mat b = ComputeFilterResponses(dusk, normalise);
    double gap = 0;
    for (int y = 0; y < a.rows; ++y) {
      for (int x = 0; x < a.cols; ++x) {
        for (int c = 0; c < 3; ++c) {  // the sigma-1 Gaussians of L, a, b
          gap +=
              std::abs(a.ptr<float>(y)[x * kNumFilters + c] - b.ptr<float>(y)[x * kNumFilters + c]);
        }
      }
    }
    return gap / static_cast<double>(a.total());
  };
  // Measured: 49.2 Lab units apart raw, 11.1 normalised (an 8-bit gain is not a gain in L, so
  // the gap cannot close completely); deterministic, the bounds leave 10 % either way.
  const double raw = colour_gap(false), normalised = colour_gap(true);
  EXPECT_GT(raw, 44.0);
  EXPECT_LT(normalised, 12.2);
}

TEST(Features, OrientationBinsHoldTheEdgeDirection) {
  // A vertical edge: the gradient points along x, orientation 0, bin 0 of 6.
  cv::Mat img(40, 80, CV_8UC3, cv::Scalar::all(40));
  img.colRange(40, 80).setTo(cv::Scalar::all(200));
  const cv::Mat samples = ComputeFilterResponses(img, true).reshape(1, 40 * 80).clone();
  PixelFeatureOptions options;
  ASSERT_EQ(options.orientation_bins, 6);
  const FeatureStack f =
      ComputeFeatures(img, TextonDictionary::Learn(samples, 4, 1), options, nullptr);
  const int first = 4 + 3;  // after the 4 texton channels and L, a, b
  const float at_edge = f.context.RectMean(first, 9, 4, 11, 6);
  EXPECT_NEAR(at_edge, 15.31F, 0.01F);  // measured; deterministic
  for (int b = 1; b < 6; ++b)
    EXPECT_LT(f.context.RectMean(first + b, 9, 4, 11, 6), 0.01F * at_edge);
  EXPECT_LT(f.context.RectMean(first, 0, 0, 5, 10), 0.01F * at_edge);  // flat: no gradient
}

TEST(Features, TextonsAreNearestCentres) {
  const cv::Mat r = ComputeFilterResponses(TestImage(), true);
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
