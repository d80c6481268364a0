// Unit tests of the odometry's parts on an exact synthetic rig: a slanted textured wall seen by a
// stereo camera whose motion is known, so every feature's disparity, every match and every pose
// has a known answer.

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <opencv2/core.hpp>
#include <random>

#include "odometry/bundle_adjustment.h"
#include "odometry/features.h"
#include "odometry/visual_odometry.h"

namespace semap {
namespace {

constexpr int kWidth = 640, kHeight = 240;
// The wall z = 12 + 0.5 x (world metres): 8.6 m away at the image's left edge, 20 m at its right.
constexpr double kWall = 12.0, kSlope = 0.5;

StereoRig Rig() {
  StereoRig rig;
  rig.left.fx = rig.left.fy = 400;
  rig.left.cx = 319.5;
  rig.left.cy = 119.5;
  rig.left.width = kWidth;
  rig.left.height = kHeight;
  rig.baseline_m = 0.5;
  return rig;
}

// Grey level of the wall at (x, y) metres: random blobs of several sizes, smooth enough to
// interpolate and textured enough for FAST.
class WallTexture {
 public:
  WallTexture() {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int i = 0; i < 40; ++i) waves_.push_back({30 * u(rng), 30 * u(rng), M_PI * u(rng)});
  }
  double operator()(double x, double y) const {
    double g = 0;
    for (const auto& [kx, ky, phase] : waves_) g += std::cos(kx * x + ky * y + phase);
    return 128 + 100 * std::tanh(g / 3);
  }

 private:
  struct Wave {
    double kx, ky, phase;
  };
  std::vector<Wave> waves_;
};

// Depth of the wall along pixel (u, v) of an unrotated camera at `camera`.
double WallDepth(const StereoRig& rig, const Vec3& camera, double u) {
  const double a = (u - rig.left.cx) / rig.left.fx;
  return (kWall + kSlope * camera.x() - camera.z()) / (1 - kSlope * a);
}

// The image of the wall seen by an unrotated camera at `camera` (the motion is a translation),
// 4 samples per pixel.
cv::Mat Render(const WallTexture& wall, const StereoRig& rig, const Vec3& camera) {
  cv::Mat image(kHeight, kWidth, CV_8UC1);
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 0; u < kWidth; ++u) {
      double sum = 0;
      for (const double du : {-0.25, 0.25}) {
        const double z = WallDepth(rig, camera, u + du);
        for (const double dv : {-0.25, 0.25}) {
          const double x = camera.x() + (u + du - rig.left.cx) / rig.left.fx * z;
          const double y = camera.y() + (v + dv - rig.left.cy) / rig.left.fy * z;
          sum += wall(x, y);
        }
      }
      image.at<uint8_t>(v, u) = cv::saturate_cast<uint8_t>(sum / 4);
    }
  }
  return image;
}

struct StereoPair {
  cv::Mat left, right;
};

StereoPair RenderPair(const WallTexture& wall, const Vec3& left_camera) {
  const StereoRig rig = Rig();
  return {Render(wall, rig, left_camera),
          Render(wall, rig, left_camera + Vec3(rig.baseline_m, 0, 0))};
}

TEST(PatchNcc, IsOneForTheSamePatchAndMinusOneForItsNegative) {
  const WallTexture wall;
  const StereoPair pair = RenderPair(wall, Vec3::Zero());
  EXPECT_NEAR(PatchNcc(pair.left, 100, 50, pair.left, 100, 50, 3), 1.0, 1e-9);
  const cv::Mat negative = 255 - pair.left;
  EXPECT_NEAR(PatchNcc(pair.left, 100, 50, negative, 100, 50, 3), -1.0, 1e-9);
  // The right patch at the wall's disparity matches (bilinear, so not exactly 1), a patch 3 px
  // off does not.
  const double d = Rig().DisparityFromDepth(WallDepth(Rig(), Vec3::Zero(), 300));
  EXPECT_GT(PatchNcc(pair.left, 300, 120, pair.right, 300 - d, 120, 3), 0.98);
  EXPECT_LT(PatchNcc(pair.left, 300, 120, pair.right, 303 - d, 120, 3), 0.7);
  EXPECT_EQ(PatchNcc(pair.left, 1, 50, pair.right, 1, 50, 3), -1.0);  // leaves the image
}

TEST(DetectStereoFeatures, FindsBucketedCornersWithTheWallsDisparity) {
  const WallTexture wall;
  const StereoPair pair = RenderPair(wall, Vec3::Zero());
  FeatureOptions options;
  const StereoFeatures f = DetectStereoFeatures(pair.left, pair.right, options);
  ASSERT_EQ(f.descriptors.rows, static_cast<int>(f.features.size()));
  // Measured: 257 features, every one with a stereo match. At most 5 per 48 px bucket: 14 x 5
  // buckets, 350 at most.
  EXPECT_GT(f.features.size(), 200u);
  EXPECT_LE(f.features.size(), 350u);
  std::map<std::pair<int, int>, int> per_bucket;
  int matched = 0, exact = 0;
  for (const StereoFeature& s : f.features) {
    const double d = Rig().DisparityFromDepth(WallDepth(Rig(), Vec3::Zero(), s.u));
    // Corners are bucketed where FAST found them; the sub-pixel step may move them up to 1.5 px,
    // so those near a bucket's edge are not counted.
    const auto near_edge = [](float x) { return std::abs(x - 48 * std::round(x / 48)) < 1.5F; };
    if (!near_edge(s.u) && !near_edge(s.v)) {
      const std::pair<int, int> bucket(static_cast<int>(s.u) / 48, static_cast<int>(s.v) / 48);
      EXPECT_LE(++per_bucket[bucket], 5);
    }
    if (!s.has_depth()) continue;
    ++matched;
    exact += std::abs(s.disparity() - d) < 0.25;
  }
  // Measured: every match within 0.25 px of the wall's disparity (10-23 px across the image).
  EXPECT_GT(matched, 0.95 * f.features.size());
  EXPECT_EQ(exact, matched);
}

TEST(StereoOdometry, PnpRansacRecoversAKnownMotionDespiteAMovingPatch) {
  const WallTexture wall;
  const StereoRig rig = Rig();
  OdometryOptions options;
  options.bundle_adjustment = false;  // PnP + RANSAC alone
  StereoOdometry odometry(rig, options);
  // Forward 0.8 m and 0.1 m to the right per frame; in the second frame a square of the image
  // is replaced by a shifted copy of itself (a moving object: its matches are outliers).
  const Vec3 step(0.1, 0, 0.8);
  for (int i = 0; i < 3; ++i) {
    StereoPair pair = RenderPair(wall, i * step);
    if (i == 1) {
      for (cv::Mat* image : {&pair.left, &pair.right}) {
        const cv::Mat moved = (*image)(cv::Rect(380, 60, 120, 120)).clone();
        moved.copyTo((*image)(cv::Rect(400, 80, 120, 120)));
      }
    }
    const OdometryFrameResult r = odometry.Track(pair.left, pair.right);
    ASSERT_NE(r.status, TrackingStatus::kLost) << r.problem;
    if (i == 0) continue;
    // Measured: 120 inliers of 133 and 137 matches (the moving patch's are left out); position
    // errors 11.3 and 4.5 mm after 0.8 and 1.6 m, rotation errors 0.9 and 0.7 mrad.
    EXPECT_LT(r.inliers, r.matches);
    EXPECT_GT(r.inliers, 100);
    EXPECT_LT((r.world_from_cam.translation() - i * step).norm(), 0.02) << "frame " << i;
    EXPECT_LT(Eigen::AngleAxisd(r.world_from_cam.linear()).angle(), 2e-3);
  }
}

TEST(SolveBundle, RecoversPerturbedPosesAndPointsFromExactObservations) {
  const StereoRig rig = Rig();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  BundleProblem problem;
  std::vector<Pose> truth;
  for (int i = 0; i < 4; ++i) {
    Pose world_from_cam = Pose::Identity();
    world_from_cam.translation() = Vec3(0.1 * i, 0, 0.8 * i);
    truth.push_back(world_from_cam.inverse());
  }
  std::vector<Vec3> points;
  for (int p = 0; p < 120; ++p) points.emplace_back(6 * u(rng), 2 * u(rng), 10 + 4 * u(rng));
  for (int i = 0; i < 4; ++i) {
    for (int p = 0; p < 120; ++p) {
      const Vec3 x = truth[i] * points[p];
      const Vec2 l = rig.left.Project(x);
      const Vec2 r = rig.left.Project(x - Vec3(rig.baseline_m, 0, 0));
      problem.observations.push_back({i, p, l.x(), l.y(), r.x()});
    }
  }
  // The first pose fixed (the gauge), the others 5 cm and 0.3 degrees off, the points 10 cm.
  problem.fixed = {true, false, false, false};
  for (int i = 0; i < 4; ++i) {
    Pose perturbed = truth[i];
    if (i > 0) {
      perturbed.translation() += Vec3(0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng));
      perturbed.linear() =
          Eigen::AngleAxisd(0.005, Vec3::UnitY()).toRotationMatrix() * perturbed.linear();
    }
    problem.cam_from_world.push_back(perturbed);
  }
  for (const Vec3& p : points) {
    problem.points_in_world.push_back(p + Vec3(0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng)));
  }
  BundleOptions options;
  options.max_iterations = 50;
  const BundleSummary s = SolveBundle(rig, problem, options);
  // Measured: 4.04 px before, 2e-9 px after 5 iterations.
  EXPECT_GT(s.initial_rms_px, 2.0);
  EXPECT_LT(s.final_rms_px, 1e-3);
  EXPECT_EQ(problem.cam_from_world[0].matrix(), truth[0].matrix());  // fixed
  for (int i = 1; i < 4; ++i) {
    EXPECT_LT((problem.cam_from_world[i].translation() - truth[i].translation()).norm(), 1e-4);
  }
}

}  // namespace
}  // namespace semap
