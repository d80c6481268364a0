#include "pipeline/depth_stage.h"

#include <cmath>

#include "pipeline/check_stage.h"
#include "pipeline/odometry_stage.h"
#include "pipeline/segments.h"

namespace semap {

namespace {

nlohmann::json Summary(const DepthSequenceSummary& result, bool consistency) {
  nlohmann::json summary = {{"frames", result.frames},
                            {"valid_pct", std::round(result.valid_pct * 10) / 10},
                            {"sgbm_ms_per_frame", std::round(result.sgbm_ms_per_frame)},
                            {"refine_ms_per_frame", std::round(result.refine_ms_per_frame)}};
  if (consistency) {
    summary["consistency_ms_per_frame"] = std::round(result.consistency_ms_per_frame);
    summary["consistency_dropped_pct"] = std::round(result.consistency_dropped_pct * 10) / 10;
  }
  if (!result.accuracy.is_null()) {
    summary["median_rel_error_pct"] =
        std::round(result.accuracy["median_rel_error_pct"].get<double>() * 100) / 100;
    summary["bad_2px_pct"] = std::round(result.accuracy["bad_2px_pct"].get<double>() * 10) / 10;
    summary["bands"] = result.accuracy["bands"];
  }
  return summary;
}

}  // namespace

StageRecord DepthStage::Merge(StageContext& context) {
  const std::filesystem::path dir = context.project.StageDir(name());
  DepthSequenceSummary result;
  std::vector<int> frames;
  for (const std::string& file : CopyCoreFrameFiles(*context.segments, name(), dir)) {
    result.outputs.push_back(file);
    const std::string filename = std::filesystem::path(file).filename().string();
    if (filename.size() == 10 && filename.ends_with(".pfm")) {
      frames.push_back(*FrameOfFileName(filename));
    }
  }
  result.frames = static_cast<int>(frames.size());
  const auto mean = [&](const char* key) {
    return FrameWeightedMean(*context.segments, name(), std::string("/") + key);
  };
  result.valid_pct = mean("valid_pct");
  result.sgbm_ms_per_frame = mean("sgbm_ms_per_frame");
  result.refine_ms_per_frame = mean("refine_ms_per_frame");
  result.consistency_ms_per_frame = mean("consistency_ms_per_frame");
  result.consistency_dropped_pct = mean("consistency_dropped_pct");
  result.accuracy = EvaluateDepthMaps(context.dataset, dir, frames, context.progress);
  StageRecord record;
  for (const std::string& file : result.outputs) record.outputs.push_back(name() + "/" + file);
  record.summary = Summary(result, consistency_.enabled());
  record.summary["merged_segments"] = context.segments->size();
  return record;
}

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
  record.summary = Summary(result, consistency_.enabled());
  return record;
}

}  // namespace semap
