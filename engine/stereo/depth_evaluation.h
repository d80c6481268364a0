#pragma once
// Accuracy of the stereo stage on the real data sets: Middlebury 2014 with ground-truth
// disparity, and KITTI frames with a LiDAR scan.

#include <filesystem>
#include <vector>

#include "eval/depth_metrics.h"
#include "io/dataset.h"
#include "stereo/disparity.h"

namespace semap {

/// Runs SGBM on a Middlebury scene folder (im0.png, im1.png, calib.txt, disp0.pfm) and scores
/// it against disp0.pfm. The disparity range is raised to cover the scene's ndisp. Throws
/// semap::Error naming a missing or malformed file.
DisparityMetrics EvaluateMiddlebury(const std::filesystem::path& scene_dir, StereoOptions options);

/// Relative depth error of SGBM depth against a LiDAR scan projected into the left image.
struct LidarDepthMetrics {
  int frame = 0;
  int64_t lidar_pixels = 0;  ///< pixels with a LiDAR return in range
  double density_pct = 0;    ///< of those, with a stereo depth
  double median_rel_error_pct = 0;
  double p90_rel_error_pct = 0;
  std::vector<DepthBandMetrics> bands;
  nlohmann::json ToJson() const;
};

/// Frame `frame` of a KITTI dataset with its right image, velodyne scan and Tr calibration.
/// Throws semap::Error when any of those is missing.
LidarDepthMetrics EvaluateAgainstLidar(const Dataset& dataset, int frame,
                                       const StereoOptions& options);

}  // namespace semap
