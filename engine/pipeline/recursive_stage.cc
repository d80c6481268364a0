#include "pipeline/recursive_stage.h"

#include <cmath>
#include <set>

#include "core/error.h"
#include "pipeline/odometry_stage.h"
#include "recursive/recursive_sequence.h"

namespace semap {

nlohmann::json RecursiveStage::options() const {
  // The model's size and time stand for its content in the cache key.
  std::error_code ec;
  const auto size = std::filesystem::file_size(model_, ec);
  const auto time = std::filesystem::last_write_time(model_, ec).time_since_epoch().count();
  return {{"model", model_.string()},
          {"model_bytes", ec ? 0 : size},
          {"model_time", ec ? 0 : time},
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
  return record;
}

}  // namespace semap
