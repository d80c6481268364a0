#include "pipeline/recursive_stage.h"

#include <cmath>
#include <set>

#include "core/error.h"
#include "pipeline/odometry_stage.h"
#include "recursive/recursive_sequence.h"

namespace semap {

StageRecord RecursiveStage::Run(StageContext& context) {
  const RecursiveModel model = RecursiveModel::Load(model_);
  const std::vector<Pose> poses = StagePoses(context.project, context.dataset, given_poses_);
  std::set<int> lost;
  if (!given_poses_) {
    if (const StageRecord* odometry = context.project.FindStage(stage_names::kOdometry)) {
      for (const nlohmann::json& failure :
           odometry->summary.value("failures", nlohmann::json::array())) {
        lost.insert(failure.at("frame").get<int>());
      }
    }
  }
  RecursiveDepthSource depth;
  if (!gt_depth_) depth.dir = context.project.layout().DepthDir();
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
