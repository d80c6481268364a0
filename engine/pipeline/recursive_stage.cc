#include "pipeline/recursive_stage.h"

#include <cmath>
#include <set>

#include "core/error.h"
#include "pipeline/odometry_stage.h"
#include "recursive/recursive_sequence.h"

namespace semap {

nlohmann::json RecursiveStage::options() const {
  return {{"model", FileFingerprint(model_)},
          {"region_size_px", options_.superpixels.region_size_px},
          {"downsample", options_.superpixels.downsample},
          {"iterations", options_.superpixels.iterations},
          {"compactness", options_.superpixels.compactness},
          {"stride", options_.features.stride},
          {"max_depth_m", options_.features.max_depth_m},
          {"recursive", options_.recursive},
          {"max_jump_m", options_.max_jump_m},
          {"max_jump_deg", options_.max_jump_deg},
          {"evidence_floor", options_.evidence_floor},
          {"given_poses", given_poses_},
          {"gt_depth", gt_depth_}};
}

StageRecord RecursiveStage::Run(StageContext& context) {
  const RecursiveModel model = RecursiveModel::Load(model_);
  const std::vector<Pose> poses = StagePoses(context.project, context.dataset, given_poses_);
  std::set<int> lost;
  if (!given_poses_) {
    if (const StageRecord* odometry = context.project.FindStage("odometry")) {
      for (const nlohmann::json& failure :
           odometry->summary.value("failures", nlohmann::json::array())) {
        lost.insert(failure.at("frame").get<int>());
      }
    }
  }
  RecursiveDepthSource depth;
  if (!gt_depth_) depth.dir = context.project.dir() / "depth";
  RecursiveRunOptions run;
  run.labeller = options_;
  const RecursiveRunSummary s =
      RunRecursiveLabelling(context.dataset, model, depth, poses, lost, run,
                            context.project.StageDir(name()), context.progress);
  StageRecord record;
  for (const std::string& file : s.outputs) record.outputs.push_back(name() + "/" + file);
  record.summary = s.ToJson();
  // Headline figures beside the nested evaluation, for the run's one-line report.
  const nlohmann::json& e = record.summary.value("evaluation", nlohmann::json());
  if (e.contains("recursive")) {
    record.summary["single_frame_global_pct"] = e["single"]["global_pct"];
    record.summary["global_pct"] = e["recursive"]["global_pct"];
    record.summary["average_pct"] = e["recursive"]["average_pct"];
  }
  if (record.summary.contains("ms_per_frame")) {
    record.summary["total_ms_per_frame"] = record.summary["ms_per_frame"]["total"];
  }
  return record;
}

}  // namespace semap
