#pragma once
// Windowed bundle adjustment of stereo observations (Ceres, robust Huber loss). Ceres stays
// private to the odometry module: this header shows only Eigen types.

#include <vector>

#include "core/camera.h"

namespace semap {

struct StereoObservation {
  int frame = 0;                      ///< index into BundleProblem::cam_from_world
  int point = 0;                      ///< index into BundleProblem::points_in_world
  double u = 0, v = 0, u_right = -1;  ///< u_right < 0: left observation only
};

struct BundleProblem {
  std::vector<Pose> cam_from_world;   ///< left camera poses, refined in place
  std::vector<bool> fixed;            ///< per pose: held constant
  std::vector<Vec3> points_in_world;  ///< refined in place
  std::vector<StereoObservation> observations;
  bool points_fixed = false;  ///< true: refine the poses only (e.g. one pose against known points)
};

struct BundleOptions {
  int max_iterations = 8;
  double huber_px = 1.5;  ///< robust loss scale, pixels
  int threads = 1;
  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("max_iterations", self.max_iterations);
    v("huber_px", self.huber_px);
    v("threads", self.threads);
  }
};

struct BundleSummary {
  double initial_rms_px = 0, final_rms_px = 0;
  int iterations = 0;
  bool converged = false;
};

/// Minimises the robust stereo reprojection error over the non-fixed poses and all points.
BundleSummary SolveBundle(const StereoRig& rig, BundleProblem& problem,
                          const BundleOptions& options);

}  // namespace semap
