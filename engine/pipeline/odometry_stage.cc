#include "pipeline/odometry_stage.h"

#include <cmath>

#include "core/error.h"
#include "io/kitti.h"

namespace semap {

StageRecord OdometryStage::Run(StageContext& context) {
  if (context.dataset.is_area()) {
    // Its drives are mapped on their given poses, which share the area's world frame; the
    // odometry of each drive starts at that drive's first pose, in a frame of its own.
    StageRecord record;
    record.summary = {{"skipped", "an area: its drives' given poses share one world frame"}};
    return record;
  }
  OdometrySequenceOptions options;
  options.odometry = options_;
  const OdometrySequenceSummary result = RunOdometry(context.dataset, options, context.progress);
  context.project.StageDir(name());
  const ProjectLayout& layout = context.project.layout();
  WriteKittiPoses(layout.OdometryPoses(), result.world_from_cam);
  StageRecord record;
  record.outputs = {layout.Relative(layout.OdometryPoses())};
  record.summary = {{"frames", result.frames},
                    {"lost", result.lost},
                    {"ms_per_frame", std::round(result.ms_per_frame)},
                    {"mean_inliers", std::round(result.mean_inliers)},
                    {"failures", result.failures}};
  if (!result.accuracy.is_null()) {
    record.summary["translation_error_pct"] =
        std::round(result.accuracy["translation_error_pct"].get<double>() * 1000) / 1000;
    record.summary["rotation_error_deg_per_m"] =
        std::round(result.accuracy["rotation_error_deg_per_m"].get<double>() * 1e5) / 1e5;
    record.summary["ate_rmse_m"] =
        std::round(result.accuracy["ate_rmse_m"].get<double>() * 1000) / 1000;
  }
  return record;
}

std::vector<Pose> StagePoses(const Project& project, const Dataset& dataset, bool given) {
  return PoseSource{given ? "dataset" : "odometry"}.Resolve(&project, &dataset);
}

}  // namespace semap
