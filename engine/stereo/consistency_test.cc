#include "stereo/consistency.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <vector>

#include "core/error.h"

namespace semap {
namespace {

// Five cameras 1 m apart along the optical axis, with a sideways step of 0.2 m for parallax,
// looking at a slanted wall z = 20 + 0.05 x (world = the centre camera's frame). Depth of the
// ray (a, b, 1) from a camera at (tx, 0, tz): (20 + 0.05 tx - tz) / (1 - 0.05 a).
constexpr int kWidth = 320, kHeight = 240, kCentre = 2;
constexpr float kSigma = 0.1F;
// The centre pixels that all four neighbours see: the frames ahead see a narrower cone.
const cv::Rect kSeenByAll(50, 30, 220, 180);

PinholeCamera Camera() {
  PinholeCamera c;
  c.fx = c.fy = 500;
  c.cx = 160;
  c.cy = 120;
  c.width = kWidth;
  c.height = kHeight;
  return c;
}

Pose WorldFromCam(int frame) {
  Pose pose = Pose::Identity();
  pose.translation() = Vec3(0.2 * (frame - kCentre), 0, frame - kCentre);
  return pose;
}

cv::Mat TrueDepth(int frame) {
  const PinholeCamera c = Camera();
  const Vec3 t = WorldFromCam(frame).translation();
  cv::Mat depth(kHeight, kWidth, CV_32FC1);
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 0; u < kWidth; ++u) {
      const double a = (u - c.cx) / c.fx;
      depth.at<float>(v, u) = static_cast<float>((20 + 0.05 * t.x() - t.z()) / (1 - 0.05 * a));
    }
  }
  return depth;
}

// The true depth with independent Gaussian noise of kSigma per frame, and its sigma map.
PosedDepth Noisy(int frame) {
  PosedDepth view{TrueDepth(frame), cv::Mat(kHeight, kWidth, CV_32FC1, cv::Scalar(kSigma)),
                  WorldFromCam(frame)};
  cv::Mat noise(kHeight, kWidth, CV_32FC1);
  cv::RNG rng(100 + frame);
  rng.fill(noise, cv::RNG::NORMAL, 0, kSigma);
  view.depth += noise;
  return view;
}

std::vector<PosedDepth> Neighbours() {
  std::vector<PosedDepth> views;
  for (int frame = 0; frame < 5; ++frame) {
    if (frame != kCentre) views.push_back(Noisy(frame));
  }
  return views;
}

double RmsError(const cv::Mat& depth, const cv::Mat& truth) {
  const cv::Mat kept = depth > 0;
  cv::Mat diff;
  cv::subtract(depth, truth, diff, kept, CV_32F);
  return std::sqrt(diff.dot(diff) / cv::countNonZero(kept));
}

TEST(DepthConsistency, DropsAFloatingOutlierAndAveragesTheRest) {
  PosedDepth centre = Noisy(kCentre);
  // A block floating 8 m in front of the wall: every neighbour sees through it.
  const cv::Rect outlier(150, 100, 20, 10);
  centre.depth(outlier).setTo(12.0F);
  const std::vector<PosedDepth> neighbours = Neighbours();
  DepthConsistencyOptions options;
  options.neighbours = 2;
  const ConsistentDepth out = MakeDepthConsistent(centre, neighbours, Camera(), options);
  EXPECT_EQ(cv::countNonZero(out.depth(outlier)), 0);
  // Where all four neighbours test a depth, a true one is dropped when all four disagree
  // beyond 2 combined sigmas. They share the centre's noise: a centre depth 3 sigmas off (0.27 %
  // of them) fails each test with probability 0.57. Measured: 52 of 39,400 (0.13 %). Near the
  // border fewer neighbours test a depth, down to one: 125 more dropped there.
  cv::Mat clean = centre.depth.clone();
  clean(outlier).setTo(0.0F);
  const int wrongly_dropped =
      cv::countNonZero((out.depth(kSeenByAll) > 0) != (clean(kSeenByAll) > 0));
  EXPECT_GT(wrongly_dropped, 0);
  EXPECT_LT(wrongly_dropped, 100);
  EXPECT_EQ(out.tested, static_cast<int64_t>(kWidth) * kHeight);
  EXPECT_GE(out.dropped, outlier.area());
  EXPECT_LT(out.dropped, outlier.area() + 300);
  // The mean of five depths of noise 0.1 m has noise 0.1 / sqrt(5) = 0.045 m. The test leaves
  // out the neighbours far from the centre's own depth, so a centre depth far off keeps more
  // of its error. Measured: 0.1000 before, 0.0511 after.
  const cv::Mat truth = TrueDepth(kCentre);
  EXPECT_NEAR(RmsError(clean(kSeenByAll), truth(kSeenByAll)), 0.1, 0.002);
  EXPECT_NEAR(RmsError(out.depth(kSeenByAll), truth(kSeenByAll)), 0.0511, 0.002);
  // The sigma of a depth every neighbour confirmed: 0.1 / sqrt(5).
  EXPECT_NEAR(out.sigma.at<float>(200, 40), kSigma / std::sqrt(5.0F), 1e-5F);
  // Without averaging the kept depths are the frame's own.
  options.average = false;
  const ConsistentDepth kept = MakeDepthConsistent(centre, neighbours, Camera(), options);
  const cv::Mat kept_mask = kept.depth > 0;
  EXPECT_EQ(cv::countNonZero((kept.depth != centre.depth) & kept_mask), 0);
  EXPECT_EQ(kept.dropped, out.dropped);
}

TEST(DepthConsistency, MinAgreeCountsTheNeighboursThatConfirm) {
  const PosedDepth centre = Noisy(kCentre);
  std::vector<PosedDepth> neighbours = Neighbours();
  neighbours[0].depth += 1.0F;  // 7 sigmas off everywhere: one of four neighbours disagrees
  DepthConsistencyOptions options;
  options.neighbours = 2;
  options.min_agree = 3;
  const ConsistentDepth three = MakeDepthConsistent(centre, neighbours, Camera(), options);
  // Where all four test it, a depth is dropped when one of the three good neighbours is off by
  // more than 2 combined sigmas: 1 - 0.954^3 = 13 % if they were independent; they share the
  // centre's noise, which makes it less likely. Measured: 11.4 %.
  const double dropped_three =
      1.0 - cv::countNonZero(three.depth(kSeenByAll)) / static_cast<double>(kSeenByAll.area());
  EXPECT_NEAR(dropped_three, 0.114, 0.005);
  options.min_agree = 4;
  const ConsistentDepth four = MakeDepthConsistent(centre, neighbours, Camera(), options);
  EXPECT_EQ(cv::countNonZero(four.depth(kSeenByAll)), 0);
}

TEST(DepthConsistency, KeepsWhatNoNeighbourCanTest) {
  const PosedDepth centre = Noisy(kCentre);
  std::vector<PosedDepth> neighbours = Neighbours();
  for (PosedDepth& n : neighbours) n.depth.setTo(0.0F);
  DepthConsistencyOptions options;
  options.neighbours = 2;
  const ConsistentDepth out = MakeDepthConsistent(centre, neighbours, Camera(), options);
  EXPECT_EQ(out.tested, 0);
  EXPECT_EQ(cv::countNonZero(out.depth != centre.depth), 0);
  EXPECT_EQ(cv::countNonZero(out.sigma != centre.sigma), 0);
}

TEST(DepthConsistency, RejectsMismatchedMapsAndBadOptions) {
  const PosedDepth centre = Noisy(kCentre);
  std::vector<PosedDepth> neighbours = Neighbours();
  neighbours[1].sigma = cv::Mat(10, 10, CV_32FC1, cv::Scalar(0.1F));
  DepthConsistencyOptions options;
  options.neighbours = 2;
  EXPECT_THROW(MakeDepthConsistent(centre, neighbours, Camera(), options), Error);
  for (auto change : {+[](DepthConsistencyOptions& o) { o.agree_sigma = 0; },
                      +[](DepthConsistencyOptions& o) { o.min_agree = 0; },
                      +[](DepthConsistencyOptions& o) { o.min_agree = 5; },
                      +[](DepthConsistencyOptions& o) { o.neighbours = -1; }}) {
    DepthConsistencyOptions bad = options;
    change(bad);
    EXPECT_THROW(bad.Check(), Error);
  }
}

}  // namespace
}  // namespace semap
