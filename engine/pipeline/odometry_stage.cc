#include "pipeline/odometry_stage.h"

#include <cmath>

#include "core/error.h"
#include "io/kitti.h"

namespace semap {

StageRecord OdometryStage::Run(StageContext& context) {
  OdometrySequenceOptions options;
  options.odometry = options_;
  const OdometrySequenceSummary result = RunOdometry(context.dataset, options, context.progress);
  const auto path = context.project.StageDir(name()) / "poses.txt";
  WriteKittiPoses(path, result.world_from_cam);
  StageRecord record;
  record.outputs = {name() + "/poses.txt"};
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
  if (given) {
    if (!dataset.has_poses()) throw Error(dataset.root(), "has no poses to use (--given-poses)");
    return dataset.poses();
  }
  if (project.FindStage("odometry") == nullptr) {
    throw Error(project.dir(), "has no odometry output; run the odometry stage first");
  }
  return ReadKittiPoses(project.dir() / "odometry" / "poses.txt");
}

}  // namespace semap
