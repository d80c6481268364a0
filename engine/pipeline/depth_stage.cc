#include "pipeline/depth_stage.h"

#include <cmath>

#include "pipeline/check_stage.h"

namespace semap {

StageRecord DepthStage::Run(StageContext& context) {
  DepthSequenceOptions options;
  options.stereo = options_;
  options.skip = BadFrames(context.project);
  const auto dir = context.project.StageDir(name());
  const DepthSequenceSummary result =
      ComputeDepthSequence(context.dataset, options, dir, context.progress);
  StageRecord record;
  for (const std::string& file : result.outputs) record.outputs.push_back(name() + "/" + file);
  record.summary = {{"frames", result.frames},
                    {"valid_pct", std::round(result.valid_pct * 10) / 10},
                    {"sgbm_ms_per_frame", std::round(result.sgbm_ms_per_frame)}};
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
