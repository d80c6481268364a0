#include "pipeline/semantic3d_stage.h"

#include <cmath>

#include "core/logging.h"
#include "pipeline/check_stage.h"
#include "pipeline/odometry_stage.h"
#include "pipeline/segments.h"

namespace semap {

StageRecord Semantic3dStage::Run(StageContext& context) {
  if (auto skipped = SkipWithoutFrameLabels(name(), labels_, context)) return *skipped;
  // No surface to label: the run finishes what it can, saying why this stage did nothing.
  if (const StageRecord* fusion = context.project.FindStage(stage_names::kFusion);
      fusion != nullptr && fusion->summary.value("faces", 1) == 0) {
    const char* why = "the fused mesh is empty: no frame gave valid depth";
    LogWarning(name() + " skipped, " + why + " (the fusion stage's warnings say why).");
    StageRecord record;
    record.summary = {{"skipped", why}};
    return record;
  }
  Semantic3dOptions options = options_;
  const std::vector<int> bad = FramesLeftOut(context);
  options.skip.insert(options.skip.end(), bad.begin(), bad.end());
  const FrameLabelSource source =
      ResolveLabelSource(labels_, context.project.dir(), context.dataset);
  const std::vector<Pose> poses = StagePoses(context.project, context.dataset, given_poses_);
  const Semantic3dSummary result =
      LabelMeshSequence(context.dataset, poses, context.project.layout().FusionMesh(), source,
                        options, context.project.StageDir(name()), context.progress);
  StageRecord record;
  for (const std::string& file : result.outputs) record.outputs.push_back(name() + "/" + file);
  auto round2 = [](double v) { return std::round(v * 100) / 100; };
  record.summary = {{"labels", source.Describe()},
                    {"frames", result.frames},
                    {"faces", result.faces},
                    {"unseen_faces", result.unseen_faces},
                    {"accumulate_s", round2(result.accumulate_s)},
                    {"label_s", round2(result.label_s)}};
  const nlohmann::json& e = result.evaluation;
  if (e.contains("reprojected_mesh")) {
    record.summary["coverage_pct"] = e["coverage_pct"];
    record.summary["image_labels_global_pct"] = e["image_labels"]["global_pct"];
    record.summary["mesh_global_pct"] = e["reprojected_mesh"]["global_pct"];
    record.summary["mesh_mean_iou_pct"] = e["reprojected_mesh"]["mean_iou_pct"];
  }
  if (e.contains("faces_vs_world")) {
    record.summary["faces_vs_world_global_pct"] = e["faces_vs_world"]["global_pct"];
    if (e["faces_vs_world"].contains("bands")) {
      record.summary["faces_vs_world_bands"] = e["faces_vs_world"]["bands"];
    }
  }
  return record;
}

}  // namespace semap
