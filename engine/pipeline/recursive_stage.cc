#include "pipeline/recursive_stage.h"

#include <cmath>
#include <optional>
#include <set>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/frame_labels.h"
#include "pipeline/odometry_stage.h"
#include "pipeline/segments.h"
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
  run.scored = context.dataset.core();
  const RecursiveRunSummary s =
      RunRecursiveLabelling(context.dataset, model, depth, poses, lost, run,
                            context.project.StageDir(name()), context.progress);
  return Record(s);
}

StageRecord RecursiveStage::Merge(StageContext& context) {
  const std::filesystem::path dir = context.project.StageDir(name());
  RecursiveRunSummary s;
  for (const std::string& file : CopyCoreFrameFiles(*context.segments, name(), dir)) {
    s.frames += std::filesystem::path(file).parent_path() == "index";
  }
  const auto mean = [&](const char* pointer) {
    return FrameWeightedMean(*context.segments, name(), pointer);
  };
  s.mean_nodes = mean("/mean_nodes");
  s.mean_ms = {mean("/ms_per_frame/superpixels"), mean("/ms_per_frame/features"),
               mean("/ms_per_frame/knn"), mean("/ms_per_frame/mst"), mean("/ms_per_frame/bp")};
  std::optional<RecursiveEvaluation> evaluation;
  for (const SegmentProject& segment : *context.segments) {
    s.fallbacks += segment.project.FindStage(name())->summary.value("fallbacks", 0);
    const std::filesystem::path file =
        segment.project.layout().RecursiveDir() / project_files::kEvaluation;
    if (!std::filesystem::exists(file)) continue;
    const auto rename = [&](const std::string& stem) { return segment.segment.GlobalStem(stem); };
    const RecursiveEvaluation e = RecursiveEvaluation::Read(file, rename);
    if (evaluation) {
      evaluation->Merge(e);
    } else {
      evaluation = e;
    }
  }
  s.outputs = {"index/", "color/", "scores/", project_files::kSummary};
  if (evaluation) {
    s.evaluation = evaluation->Scores();
    evaluation->Write(dir / project_files::kEvaluation);
    s.outputs.push_back(project_files::kEvaluation);
  }
  WriteTextFileAtomically(dir / project_files::kSummary, s.ToJson().dump(2) + "\n");
  StageRecord record = Record(s);
  record.summary["merged_segments"] = context.segments->size();
  return record;
}

StageRecord RecursiveStage::Record(const RecursiveRunSummary& s) const {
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
