// Stereo depth accuracy on the real data in ../shared/data. The bounds are the figures measured
// with the default StereoOptions (docs/results.md) plus a margin; a regression of the matcher or
// of the calibration handling breaks them.

#include <gtest/gtest.h>

#include "io/dataset.h"
#include "stereo/depth_evaluation.h"
#include "testing.h"

namespace semap {
namespace {

TEST(StereoAccuracy, MiddleburyMotorcycle) {
  SEMAP_REQUIRE_SHARED_DATA("middlebury/motorcycle/disp0.pfm");
  const DisparityMetrics m =
      EvaluateMiddlebury(testing::SharedDataDir() / "middlebury/motorcycle", StereoOptions{});
  // Measured: bad-2 12.4 % (invalid pixels counted as bad), bad-4 11.2 %, 6.0 % bad-2 among
  // valid pixels, MAE 0.975 px, median |error| 0.140 px, 93.2 % density. Without the left-border
  // padding bad-2 was 26 %; with OpenCV's parabola sub-pixel reading the median was 0.175 px.
  EXPECT_LT(m.median_abs_error_px, 0.16);
  EXPECT_LT(m.bad_2_pct, 14.5);
  EXPECT_LT(m.bad_4_pct, 13.0);
  EXPECT_LT(m.bad_2_valid_pct, 7.5);
  EXPECT_LT(m.mae_px, 1.2);
  EXPECT_GT(m.density_pct, 90.0);
}

TEST(StereoAccuracy, KittiFrame0AgainstLidar) {
  SEMAP_REQUIRE_SHARED_DATA("kitti-mini/velodyne/000000.bin");
  const Dataset dataset = Dataset::Open(testing::SharedDataDir() / "kitti-mini");
  const LidarDepthMetrics m = EvaluateAgainstLidar(dataset, 0, StereoOptions{});
  // Measured: median 1.50 %, 90th percentile 12.25 % over 19.3k LiDAR pixels, 87 % of them
  // with a stereo depth (parabola sub-pixel reading: 1.55 and 12.2 %). (The LiDAR sees from 0.27 m
  // behind the camera, so occlusion edges differ.)
  EXPECT_GT(m.lidar_pixels, 15000);
  EXPECT_LT(m.median_rel_error_pct, 2.5);
  EXPECT_LT(m.p90_rel_error_pct, 15.0);
  EXPECT_GT(m.density_pct, 83.0);
}

}  // namespace
}  // namespace semap
