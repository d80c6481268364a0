#include "pipeline/octree_stage.h"

#include <cmath>

#include "io/frame_labels.h"
#include "pipeline/check_stage.h"
#include "pipeline/odometry_stage.h"
#include "pipeline/segments.h"

namespace semap {

StageRecord OctreeStage::Merge(StageContext& context) {
  StageRecord record = Build(context, SegmentParts(*context.segments, [](const ProjectLayout& l) {
                               return l.SemanticOctree();
                             }));
  NoteMerge(record, *context.segments, name(), "insert_ms_per_frame");
  return record;
}

StageRecord OctreeStage::Build(StageContext& context,
                               std::vector<std::filesystem::path> merge_trees) const {
  OctreeSequenceOptions options = options_;
  options.merge_trees = std::move(merge_trees);
  const std::vector<int> bad = FramesLeftOut(context);
  options.skip.insert(options.skip.end(), bad.begin(), bad.end());
  const ProjectLayout& layout = context.project.layout();
  if (!gt_depth_ && !options.lidar) options.depth_dir = layout.DepthDir();
  // The labels stage's class scores: <dir>/%06d.npz, the layout scores_dir names.
  const std::filesystem::path scores = ClassScoresDir(layout.LabelsDir());
  if (!options.gt_labels && !options.scores_dir && !options.lidar &&
      std::filesystem::is_directory(scores)) {
    options.scores_dir = scores;
  }
  const std::vector<Pose> poses = StagePoses(context.project, context.dataset, given_poses_);
  const OctreeSequenceSummary result = BuildOctreeSequence(
      context.dataset, poses, options, context.project.StageDir(name()), context.progress);
  StageRecord record;
  for (const std::string& file : result.outputs) record.outputs.push_back(name() + "/" + file);
  auto round1 = [](double v) { return std::round(v * 10) / 10; };
  record.summary = {{"labels", options.gt_labels    ? "ground truth"
                               : options.scores_dir ? options.scores_dir->string()
                                                    : "none"},
                    {"frames", result.frames},
                    {"skipped", result.skipped},
                    {"insert_ms_per_frame", round1(result.insert_ms_per_frame)},
                    {"leaves", result.tree["leaves"]},
                    {"occupied_leaves", result.tree["occupied_leaves"]},
                    {"labelled_leaves", result.tree["labelled_leaves"]},
                    {"memory_mb", result.tree["memory_mb"]}};
  if (!result.crf.is_null()) {
    record.summary["labelled_before_crf_pct"] = round1(result.crf["labelled_before_pct"]);
    record.summary["labelled_after_crf_pct"] = round1(result.crf["labelled_after_pct"]);
  }
  const nlohmann::json& e = result.evaluation;
  if (e.contains("occupancy")) {
    record.summary["occupied_near_surface_pct"] =
        round1(e["occupancy"]["occupied_near_surface_pct"]);
    record.summary["free_off_surface_pct"] = round1(e["occupancy"]["free_off_surface_pct"]);
    if (e["occupancy"].contains("occupied_bands")) {
      record.summary["occupied_near_surface_bands"] = e["occupancy"]["occupied_bands"];
    }
  }
  for (const char* key : {"labels_before_crf", "labels_after_crf"}) {
    if (e.contains(key)) {
      record.summary[std::string(key) + "_accuracy_pct"] = round1(e[key]["accuracy_pct"]);
    }
  }
  return record;
}

}  // namespace semap
