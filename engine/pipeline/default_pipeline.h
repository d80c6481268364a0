#pragma once

#include "fusion/rolling_tsdf.h"
#include "odometry/visual_odometry.h"
#include "pipeline/pipeline.h"
#include "stereo/disparity.h"

namespace semap {

/// Options of every stage of `semap run`, each with documented defaults.
struct PipelineConfig {
  StereoOptions stereo;
  OdometryOptions odometry;
  FusionOptions fusion;
  /// Later stages use the dataset's own poses (ground truth, GPS/INS) instead of the odometry.
  bool given_poses = false;
  /// The fusion stage fuses the dataset's ground-truth depth instead of the depth stage's.
  bool gt_depth = false;
};

/// The stages of `semap run`, in dependency order.
Pipeline MakeDefaultPipeline(const PipelineConfig& config);

}  // namespace semap
