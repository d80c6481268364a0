#pragma once
// Trajectory accuracy: the KITTI odometry metrics (Geiger et al. 2012, devkit evaluate_odometry)
// and the absolute trajectory error after a rigid alignment.

#include <nlohmann/json.hpp>
#include <vector>

#include "core/pose.h"

namespace semap {

struct OdometryMetrics {
  /// Mean over all sub-sequences of 100, 200, ..., 800 m (starting every `step` frames) of the
  /// translation error of the relative pose divided by the length, in percent.
  double translation_error_pct = 0;
  /// The same for the rotation angle of the relative pose error, in degrees per metre.
  double rotation_error_deg_per_m = 0;
  int segments = 0;  ///< sub-sequences evaluated
  /// Absolute trajectory error: RMSE of camera centres after the best rigid alignment
  /// (Horn / Umeyama without scale) of the estimate onto the ground truth, metres.
  double ate_rmse_m = 0;
  double path_length_m = 0;
  std::vector<double> lengths_m;                  ///< per segment length (100 ... 800)
  std::vector<double> length_translation_pct;     ///< mean translation error per length
  std::vector<double> length_rotation_deg_per_m;  ///< mean rotation error per length
  nlohmann::json ToJson() const;
};

/// Both trajectories are world_from_cam, one pose per frame (same count). Segments longer than
/// the trajectory are skipped; when none fits (short test runs) the lengths are scaled down to
/// 1/8 ... 8/8 of the path so short runs still get a relative figure. Throws semap::Error when
/// the counts differ or fewer than 2 poses are given.
OdometryMetrics EvaluateOdometry(const std::vector<Pose>& ground_truth,
                                 const std::vector<Pose>& estimate, int step = 10);

}  // namespace semap
