#include "pipeline/groundmap_stage.h"

#include <cmath>

#include "io/frame_labels.h"
#include "pipeline/check_stage.h"
#include "pipeline/odometry_stage.h"
#include "pipeline/segments.h"

namespace semap {

StageRecord GroundmapStage::Merge(StageContext& context) {
  StageRecord record = Build(context, SegmentParts(*context.segments, [](const ProjectLayout& l) {
                               return l.GroundMapVotes();
                             }));
  NoteMerge(record, *context.segments, name(), "vote_ms_per_frame");
  return record;
}

StageRecord GroundmapStage::Build(StageContext& context,
                                  std::vector<std::filesystem::path> merge_votes) const {
  if (auto skipped = SkipWithoutFrameLabels(name(), labels_, context)) return *skipped;
  StageRecord record;
  GroundMapSequenceOptions options = options_;
  options.merge_votes = std::move(merge_votes);
  options.labels = ResolveLabelSource(labels_, context.project.dir(), context.dataset);
  const std::vector<int> bad = FramesLeftOut(context);
  options.skip.insert(options.skip.end(), bad.begin(), bad.end());
  if (options.height == GroundMapSequenceOptions::Height::kStereo ||
      options.map.vote == GroundMapOptions::Vote::kDepth) {
    options.depth_dir = context.project.layout().DepthDir();
  }
  const std::vector<Pose> poses = StagePoses(context.project, context.dataset, given_poses_);
  const GroundMapSequenceSummary result = BuildGroundMapSequence(
      context.dataset, poses, options, context.project.StageDir(name()), context.progress);
  for (const std::string& file : result.outputs) record.outputs.push_back(name() + "/" + file);
  auto round1 = [](double v) { return std::round(v * 10) / 10; };
  record.summary = {{"labels", options.labels.Describe()},
                    {"frames", result.frames},
                    {"observed_cells", result.observed_cells},
                    {"mean_height_m", std::round(result.mean_height_m * 1000) / 1000},
                    {"plane_fallbacks", result.plane_fallbacks},
                    {"vote_ms_per_frame", round1(result.vote_ms_per_frame)},
                    {"crf_s", round1(result.crf_seconds)},
                    {"peak_tiles_mb", round1(result.stats.peak_resident_mb)}};
  if (result.top_down.contains("accuracy")) {
    // From above against the synthetic world (groundmap/top_down.h).
    const nlohmann::json& t = result.top_down;
    record.summary["top_down_pct"] = round1(100 * t["accuracy"].get<double>());
    record.summary["shadow_pct"] = std::round(1000 * t["shadow_share"].get<double>()) / 10;
    if (t.contains("bands")) record.summary["top_down_bands"] = t["bands"];
    if (t["vehicle_iou"].is_number()) {
      record.summary["vehicle_iou"] = std::round(1000 * t["vehicle_iou"].get<double>()) / 1000;
    }
  }
  const nlohmann::json& e = result.evaluation;
  if (e.contains("after_crf")) {
    record.summary["global_before_crf_pct"] =
        round1(100 * e["before_crf"]["summary"]["global_accuracy"].get<double>());
    record.summary["global_pct"] =
        round1(100 * e["after_crf"]["summary"]["global_accuracy"].get<double>());
    record.summary["mean_iou_pct"] =
        round1(100 * e["after_crf"]["summary"]["mean_iou"].get<double>());
  }
  return record;
}

}  // namespace semap
