#include "pipeline/depth_stage.h"

#include <cmath>

#include "pipeline/check_stage.h"
#include "pipeline/odometry_stage.h"

namespace semap {

StageRecord DepthStage::Run(StageContext& context) {
  DepthSequenceOptions options;
  options.stereo = options_;
  options.consistency = consistency_;
  if (consistency_.enabled()) {
    options.world_from_ref = StagePoses(context.project, context.dataset, given_poses_);
  }
  options.skip = BadFrames(context.project);
  const auto dir = context.project.StageDir(name());
  const DepthSequenceSummary result =
      ComputeDepthSequence(context.dataset, options, dir, context.progress);
  StageRecord record;
  for (const std::string& file : result.outputs) record.outputs.push_back(name() + "/" + file);
  record.summary = {{"frames", result.frames},
                    {"valid_pct", std::round(result.valid_pct * 10) / 10},
                    {"sgbm_ms_per_frame", std::round(result.sgbm_ms_per_frame)},
                    {"refine_ms_per_frame", std::round(result.refine_ms_per_frame)}};
  if (consistency_.enabled()) {
    record.summary["consistency_ms_per_frame"] = std::round(result.consistency_ms_per_frame);
    record.summary["consistency_dropped_pct"] =
        std::round(result.consistency_dropped_pct * 10) / 10;
  }
  if (!result.accuracy.is_null()) {
    record.summary["median_rel_error_pct"] =
        std::round(result.accuracy["median_rel_error_pct"].get<double>() * 100) / 100;
    record.summary["bad_2px_pct"] =
        std::round(result.accuracy["bad_2px_pct"].get<double>() * 10) / 10;
    record.summary["bands"] = result.accuracy["bands"];
  }
  return record;
}

}  // namespace semap
