#pragma once
// Visual odometry over a dataset: poses of the dataset's reference camera (KITTI: cam0) in the
// KITTI poses format, with failures reported and, when the dataset has poses, the KITTI metrics.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/progress.h"
#include "io/dataset.h"
#include "odometry/visual_odometry.h"

namespace semap {

struct OdometrySequenceOptions {
  OdometryOptions odometry;
  int first_frame = 0;
  int end_frame = -1;  ///< one past the last; -1 = to the end
  /// Anchor the first estimated pose at the dataset's first pose when it has poses, so estimates
  /// and ground truth share a frame (the metrics do not depend on this).
  bool anchor_to_dataset = true;
};

struct OdometrySequenceSummary {
  std::vector<Pose> world_from_cam;  ///< reference camera, one per processed frame
  int frames = 0;
  int lost = 0;
  nlohmann::json failures = nlohmann::json::array();  ///< {frame, problem}
  double ms_per_frame = 0;  ///< mean Track() time (features, matching, PnP, BA)
  double mean_inliers = 0;
  nlohmann::json accuracy;  ///< OdometryMetrics against the dataset's poses, if any
  nlohmann::json ToJson() const;
};

/// Runs the odometry over the frame range. Frames that cannot be read are tracking failures,
/// not errors. Throws semap::Error for bad options or a dataset without right images,
/// semap::Cancelled on cancel.
OdometrySequenceSummary RunOdometry(const Dataset& dataset, const OdometrySequenceOptions& options,
                                    Progress& progress);

}  // namespace semap
