#include "eval/odometry_metrics.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "io/kitti.h"
#include "testing.h"

namespace semap {
namespace {

std::vector<Pose> StraightLine(int n, double step_m) {
  std::vector<Pose> poses(n, Pose::Identity());
  for (int i = 0; i < n; ++i) poses[i].translation() = Vec3(0, 0, step_m * i);
  return poses;
}

TEST(OdometryMetrics, PerfectEstimateHasNoError) {
  const auto gt = StraightLine(200, 1.0);
  const auto m = EvaluateOdometry(gt, gt);
  EXPECT_GT(m.segments, 0);
  EXPECT_NEAR(m.translation_error_pct, 0, 1e-9);
  EXPECT_NEAR(m.ate_rmse_m, 0, 1e-9);
}

TEST(OdometryMetrics, ScaleDriftOfOnePercentReadsOnePercent) {
  const auto gt = StraightLine(1000, 1.0);
  const auto est = StraightLine(1000, 1.01);
  const auto m = EvaluateOdometry(gt, est);
  // As in the KITTI devkit a segment ends at the first frame beyond its length and the error is
  // divided by the nominal length: one 1 m frame more per 100..800 m reads up to 1 % high.
  EXPECT_NEAR(m.translation_error_pct, 1.0, 0.01);
  EXPECT_NEAR(m.rotation_error_deg_per_m, 0.0, 1e-9);
  EXPECT_EQ(m.lengths_m.size(), 8u);
}

TEST(OdometryMetrics, RigidlyMovedEstimateHasNoAteAfterAlignment) {
  SEMAP_REQUIRE_SHARED_DATA("kitti00-poses/00.txt");
  const auto gt = ReadKittiPoses(testing::SharedDataDir() / "kitti00-poses/00.txt");
  Pose offset = Pose::Identity();
  offset.linear() = Eigen::AngleAxisd(0.3, Vec3::UnitY()).toRotationMatrix();
  offset.translation() = Vec3(5, -1, 20);
  std::vector<Pose> est;
  for (const Pose& p : gt) est.push_back(offset * p);
  const auto m = EvaluateOdometry(gt, est);
  EXPECT_NEAR(m.ate_rmse_m, 0, 1e-6);
  EXPECT_NEAR(m.translation_error_pct, 0, 1e-6);  // relative poses are unchanged
  EXPECT_NEAR(m.path_length_m, 3724, 30);
}

TEST(OdometryMetrics, HeadingErrorShowsAsRotationPerMetre) {
  const auto gt = StraightLine(300, 1.0);
  std::vector<Pose> est = gt;
  // A 0.001 rad yaw error per frame accumulates as a curve.
  Pose current = Pose::Identity();
  Pose step = Pose::Identity();
  step.linear() = Eigen::AngleAxisd(0.001, Vec3::UnitY()).toRotationMatrix();
  step.translation() = Vec3(0, 0, 1);
  for (size_t i = 0; i < est.size(); ++i) {
    est[i] = current;
    current = current * step;
  }
  const auto m = EvaluateOdometry(gt, est);
  EXPECT_NEAR(m.rotation_error_deg_per_m, 0.001 * 180 / M_PI, 0.01 * 0.001 * 180 / M_PI);
  // The same rate at every segment length (100 and 200 m fit in the 299 m path).
  ASSERT_EQ(m.length_rotation_deg_per_m.size(), 2U);
  for (double r : m.length_rotation_deg_per_m) {
    EXPECT_NEAR(r, 0.001 * 180 / M_PI, 0.01 * 0.001 * 180 / M_PI);
  }
  EXPECT_THROW(EvaluateOdometry(gt, StraightLine(10, 1)), Error);
}

}  // namespace
}  // namespace semap
