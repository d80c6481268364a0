#include "segmentation/image_crf.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <limits>
#include <map>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace semap {
namespace {

// A 160x120 image of four flat-coloured regions (labels 0..3) with mild pixel noise, and class
// scores that favour the right label but are corrupted in blobs.
struct Scene {
  cv::Mat bgr;
  cv::Mat truth;
  ClassScores scores;
};

Scene MakeScene() {
  Scene s;
  const int w = 160;
  const int h = 120;
  s.truth = cv::Mat(h, w, CV_8UC1);
  s.bgr = cv::Mat(h, w, CV_8UC3);
  const cv::Vec3b colours[4] = {{200, 60, 60}, {60, 200, 60}, {60, 60, 200}, {200, 200, 60}};
  cv::RNG rng(3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int region = (x >= 70 ? 1 : 0) + (y >= 50 ? 2 : 0);
      s.truth.at<uchar>(y, x) = static_cast<uchar>(region);
      cv::Vec3b c = colours[region];
      for (int k = 0; k < 3; ++k) c[k] = cv::saturate_cast<uchar>(c[k] + rng.gaussian(4.0));
      s.bgr.at<cv::Vec3b>(y, x) = c;
    }
  }
  s.scores = ClassScores(w, h, 4);
  std::vector<cv::Mat> noise(4);
  for (auto& n : noise) {
    n.create(h, w, CV_32FC1);
    rng.fill(n, cv::RNG::NORMAL, 0.0, 1.0);
    cv::GaussianBlur(n, n, cv::Size(0, 0), 3.0);
    n *= 12.0;
  }
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      auto p = s.scores.pixel(x, y);
      float sum = 0.0F;
      for (int l = 0; l < 4; ++l) {
        p[l] = std::exp((l == s.truth.at<uchar>(y, x) ? 1.0F : 0.0F) + noise[l].at<float>(y, x));
        sum += p[l];
      }
      for (float& v : p) v /= sum;
    }
  }
  return s;
}

double Accuracy(const cv::Mat& labels, const cv::Mat& truth) {
  return static_cast<double>(cv::countNonZero(labels == truth)) /
         static_cast<double>(truth.total());
}

TEST(MeanShiftSegmentsTest, FlatRegionsBecomePureSegments) {
  const Scene scene = MakeScene();
  int count = 0;
  const cv::Mat ids = MeanShiftSegments(scene.bgr, {}, &count);
  EXPECT_GE(count, 4);
  EXPECT_LE(count, 12);  // noise may split a region a little, never shatter it
  // Purity: every segment lies inside one region.
  std::vector<std::array<int, 4>> votes(count, {0, 0, 0, 0});
  for (int p = 0; p < scene.truth.rows * scene.truth.cols; ++p) {
    ++votes[ids.ptr<int>()[p]][scene.truth.data[p]];
  }
  int impure = 0;
  for (const auto& v : votes)
    impure += v[0] + v[1] + v[2] + v[3] - *std::max_element(v.begin(), v.end());
  EXPECT_LT(impure, static_cast<int>(scene.truth.total() / 100));
}

TEST(ImageCrfTest, PairwiseAndHigherOrderTermsRepairTheUnaryLabelling) {
  const Scene scene = MakeScene();
  ImageCrfOptions unary_only;
  unary_only.theta_p = 0.0F;
  unary_only.theta_v = 0.0F;
  unary_only.segmentations.clear();
  ImageCrfOptions pairwise = unary_only;
  pairwise.theta_p = 0.5F;
  pairwise.theta_v = 4.0F;
  const ImageCrfOptions full;  // Potts + Robust P^N by default

  const ImageCrfResult u = LabelImageCrf(scene.scores, scene.bgr, unary_only);
  const ImageCrfResult p = LabelImageCrf(scene.scores, scene.bgr, pairwise);
  const ImageCrfResult f = LabelImageCrf(scene.scores, scene.bgr, full);
  const double acc_u = Accuracy(u.labels, scene.truth);
  const double acc_p = Accuracy(p.labels, scene.truth);
  const double acc_f = Accuracy(f.labels, scene.truth);
  std::printf("accuracy unary %.3f, Potts %.3f, Potts + P^N %.3f; %s\n", acc_u, acc_p, acc_f,
              f.expansion.BriefReport().c_str());
  std::printf("segmentations %.3f s, build %.3f s\n", f.segmentation_seconds, f.build_seconds);
  // Measured: unary 0.53, Potts 0.94, Potts + P^N 1.00 (seeded); the margins leave room.
  EXPECT_LT(acc_u, 0.8);
  EXPECT_GT(acc_p, acc_u + 0.1);
  EXPECT_GT(acc_f, acc_p);
  EXPECT_GT(acc_f, 0.95);
  EXPECT_GT(f.cliques, 4);
  for (const auto* r : {&p, &f}) {
    EXPECT_LT(r->expansion.final_energy, r->expansion.initial_energy);
    EXPECT_NEAR(r->final_parts.total(), r->expansion.final_energy,
                1e-6 * std::abs(r->expansion.final_energy));
  }
}

TEST(ImageCrfTest, DefaultSolverMatchesExactExpansion) {
  const Scene scene = MakeScene();
  const ImageCrfOptions fast;  // margin 2, one sweep, from the 4x4- and 2x2-block solutions
  ImageCrfOptions exact;
  exact.expansion = {.max_sweeps = 3, .candidate_margin = std::numeric_limits<float>::infinity()};
  exact.coarse_levels = 0;
  const ImageCrfResult p = LabelImageCrf(scene.scores, scene.bgr, fast);
  const ImageCrfResult e = LabelImageCrf(scene.scores, scene.bgr, exact);
  const double excess = p.expansion.final_energy / e.expansion.final_energy - 1.0;
  std::printf("default: %s\nexact:   %s\nenergy %+.4f %%, accuracy %.4f vs %.4f\n",
              p.expansion.BriefReport().c_str(), e.expansion.BriefReport().c_str(), 100.0 * excess,
              Accuracy(p.labels, scene.truth), Accuracy(e.labels, scene.truth));
  // Both start from the unary argmin's energy, the coarse levels included.
  EXPECT_NEAR(p.expansion.initial_energy, e.expansion.initial_energy,
              1e-9 * std::abs(e.expansion.initial_energy));
  // Measured: the same energy (to 1e-6) and accuracy (1.0) from 0.39x the graph nodes of the
  // exact expansion; the bounds leave room for other seeds.
  EXPECT_LT(excess, 0.003);
  EXPECT_GT(Accuracy(p.labels, scene.truth), Accuracy(e.labels, scene.truth) - 0.003);
}

// Odd sizes leave half blocks at the right and bottom edges, at every coarse level.
TEST(ImageCrfTest, CoarseToFineHandlesOddSizes) {
  const Scene scene = MakeScene();
  const cv::Rect crop(0, 0, 157, 119);
  ClassScores scores(crop.width, crop.height, scene.scores.num_labels);
  for (int y = 0; y < crop.height; ++y) {
    for (int x = 0; x < crop.width; ++x) {
      const auto from = scene.scores.pixel(x, y);
      std::copy(from.begin(), from.end(), scores.pixel(x, y).begin());
    }
  }
  const cv::Mat bgr = scene.bgr(crop).clone();
  ImageCrfOptions exact;
  exact.expansion = {.max_sweeps = 3, .candidate_margin = std::numeric_limits<float>::infinity()};
  exact.coarse_levels = 0;
  const ImageCrfResult p = LabelImageCrf(scores, bgr, {});
  const ImageCrfResult e = LabelImageCrf(scores, bgr, exact);
  ASSERT_EQ(p.labels.size(), crop.size());
  EXPECT_NEAR(p.final_parts.total(), p.expansion.final_energy,
              1e-6 * std::abs(p.expansion.final_energy));
  const double excess = p.expansion.final_energy / e.expansion.final_energy - 1.0;
  std::printf("157x119: energy %+.5f %% against exact expansion\n", 100.0 * excess);
  // Measured: the exact energy (+0.00000 %) here too; the bound leaves room for other seeds.
  EXPECT_LT(excess, 0.003);
}

TEST(ImageCrfTest, ClassWeightedPottsKeepsAThinClass) {
  // A flat 120x60 image, class 0 everywhere but a 2-pixel column of class 1 (x = 40, 41), whose
  // pixels score 0.55 for class 1 against 0.25 for class 0. 4-connected Potts of constant weight
  // 1: the column saves 2 log(0.55 / 0.25) = 1.58 per row, and its two boundary edges cost 2 per
  // row with plain Potts, so the CRF removes it; with class 1's boundary cost 0 an edge between
  // the classes costs (0 + 1) / 2, 1 per row, so the column stays.
  const int w = 120;
  const int h = 60;
  const cv::Mat bgr(h, w, CV_8UC3, cv::Scalar(90, 90, 90));
  ClassScores scores(w, h, 3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const bool column = x == 40 || x == 41;
      const auto p = scores.pixel(x, y);
      p[0] = column ? 0.25F : 0.7F;
      p[1] = column ? 0.55F : 0.1F;
      p[2] = 0.2F;
    }
  }
  ImageCrfOptions options;
  options.neighbourhood = 4;
  options.theta_p = 1.0F;
  options.theta_v = 0.0F;
  options.segmentations.clear();
  auto column_pixels = [&](const ImageCrfOptions& o) {
    const cv::Mat labels = LabelImageCrf(scores, bgr, o).labels;
    return cv::countNonZero(labels == 1);
  };
  EXPECT_EQ(column_pixels(options), 0);
  options.boundary_costs = {1.0F, 0.0F, 1.0F};
  EXPECT_EQ(column_pixels(options), 2 * h);
}

// The energy of a 3x2 image by hand: unaries -w log max(p, floor), Potts edges theta_p +
// theta_v exp(-beta |dI|^2) to the right, below and (8-connected) on both diagonals scaled by
// 1/sqrt(2), and one P^N clique per segment of at least two pixels.
TEST(BuildImageEnergy, UnariesEdgesAndCliquesHaveTheirKnownValues) {
  cv::Mat bgr(2, 3, CV_8UC3, cv::Scalar(10, 10, 10));
  bgr.at<cv::Vec3b>(0, 2) = {20, 10, 10};  // 10 grey levels off in one channel: |dI|^2 = 100
  ClassScores scores(3, 2, 2);
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 3; ++x) {
      scores.pixel(x, y)[0] = 0.75F;
      scores.pixel(x, y)[1] = 0.25F;
    }
  }
  scores.pixel(1, 1)[0] = 1.0F;
  scores.pixel(1, 1)[1] = 0.0F;  // clamped to min_probability
  ImageCrfOptions options;
  options.unary_weight = 2.0F;
  options.theta_p = 0.5F;
  options.theta_v = 4.0F;
  options.theta_beta = 0.01F;
  // Segments: pixels 0, 1, 3, 4 (the left 2x2) in one, 2 and 5 each alone (no clique).
  cv::Mat ids = (cv::Mat_<int>(2, 3) << 0, 0, 1, 0, 0, 2);
  const crf::Energy energy = BuildImageEnergy(scores, bgr, {ids}, options);
  ASSERT_EQ(energy.num_nodes(), 6);
  ASSERT_EQ(energy.num_labels(), 2);
  EXPECT_NEAR(energy.unary(0)[0], -2 * std::log(0.75), 1e-6);
  EXPECT_NEAR(energy.unary(0)[1], -2 * std::log(0.25), 1e-6);
  EXPECT_NEAR(energy.unary(4)[1], -2 * std::log(1e-3), 1e-4);
  // 4 right + 3 down + 2 + 2 diagonal edges; the three touching pixel 2 see the colour step.
  std::map<std::pair<int, int>, float> weight;
  for (const crf::PottsEdge& e : energy.edges()) weight[{e.i, e.j}] = e.weight;
  ASSERT_EQ(weight.size(), 11u);
  const float flat = 0.5F + 4.0F, step = 0.5F + 4.0F * std::exp(-0.01F * 100);
  const float diagonal = static_cast<float>(M_SQRT1_2);
  EXPECT_NEAR(weight.at({0, 1}), flat, 1e-6);
  EXPECT_NEAR(weight.at({1, 2}), step, 1e-6);
  EXPECT_NEAR(weight.at({2, 5}), step, 1e-6);
  EXPECT_NEAR(weight.at({0, 3}), flat, 1e-6);
  EXPECT_NEAR(weight.at({0, 4}), diagonal * flat, 1e-6);
  EXPECT_NEAR(weight.at({1, 5}), diagonal * flat, 1e-6);
  EXPECT_NEAR(weight.at({2, 4}), diagonal * step, 1e-6);
  for (const auto& [i, j] : std::vector<std::pair<int, int>>{{3, 4}, {4, 5}, {1, 4}}) {
    EXPECT_NEAR(weight.at({i, j}), flat, 1e-6) << i << "-" << j;
  }
  EXPECT_NEAR(weight.at({1, 3}), diagonal * flat, 1e-6);
  ASSERT_EQ(energy.cliques().size(), 1u);
  const auto members = energy.clique_nodes(energy.cliques()[0]);
  EXPECT_EQ(std::vector<std::uint32_t>(members.begin(), members.end()),
            (std::vector<std::uint32_t>{0, 1, 3, 4}));
}

TEST(ImageCrfTest, RejectsBadOptions) {
  const Scene scene = MakeScene();
  ImageCrfOptions options;
  options.neighbourhood = 6;
  EXPECT_THROW(LabelImageCrf(scene.scores, scene.bgr, options), Error);
  options = {};
  options.pn_truncation = 0.7F;
  EXPECT_THROW(LabelImageCrf(scene.scores, scene.bgr, options), Error);
  options = {};
  options.boundary_costs = {1.0F, 0.5F};  // the scores have 4 classes
  EXPECT_THROW(LabelImageCrf(scene.scores, scene.bgr, options), Error);
  options.boundary_costs = {1.0F, 0.5F, -1.0F, 1.0F};
  EXPECT_THROW(LabelImageCrf(scene.scores, scene.bgr, options), Error);
}

}  // namespace
}  // namespace semap
