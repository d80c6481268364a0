#include "pipeline/fusion_stage.h"

#include <cmath>

#include "pipeline/check_stage.h"
#include "pipeline/odometry_stage.h"
#include "pipeline/segments.h"

namespace semap {

StageRecord FusionStage::Merge(StageContext& context) {
  StageRecord record = Build(context, SegmentParts(*context.segments, [](const ProjectLayout& l) {
                               return l.FusionTiles();
                             }));
  NoteMerge(record, *context.segments, name(), "integration_ms_per_frame");
  return record;
}

StageRecord FusionStage::Build(StageContext& context,
                               std::vector<std::filesystem::path> merge_tiles) const {
  FusionSequenceOptions options;
  options.fusion = options_;
  options.merge_tiles = std::move(merge_tiles);
  options.skip = FramesLeftOut(context);
  if (!gt_depth_) options.depth_dir = context.project.layout().DepthDir();
  const std::vector<Pose> poses = StagePoses(context.project, context.dataset, given_poses_);
  const FusionSequenceSummary result = FuseSequence(
      context.dataset, poses, options, context.project.StageDir(name()), context.progress);
  StageRecord record;
  for (const std::string& file : result.totals.outputs) {
    record.outputs.push_back(name() + "/" + file);
  }
  record.summary = {
      {"frames", result.frames},
      {"skipped", result.skipped},
      {"vertices", result.totals.vertices},
      {"faces", result.totals.faces},
      {"tiles", result.totals.tiles},
      {"tile_writes", result.totals.tile_writes},
      {"tile_reloads", result.totals.tile_reloads},
      {"integration_ms_per_frame", std::round(result.integration_ms_per_frame * 10) / 10},
      {"mesh_s", std::round(result.totals.mesh_seconds * 100) / 100}};
  if (!result.accuracy.is_null()) {
    record.summary["accuracy_pct"] =
        std::round(result.accuracy["accuracy_pct"].get<double>() * 10) / 10;
    record.summary["completeness_pct"] =
        std::round(result.accuracy["completeness_pct"].get<double>() * 10) / 10;
    if (result.accuracy.contains("bands")) record.summary["bands"] = result.accuracy["bands"];
  }
  return record;
}

}  // namespace semap
