#pragma once

#include <filesystem>
#include <string>

#include "pipeline/odometry_stage.h"
#include "pipeline/pipeline_config.h"
#include "semantic3d/gt_export.h"

namespace semap {

/// What an export of a project's frames reads besides the mesh (semantic3d/gt_export.h): the
/// frames' depth maps from `depth_dir` when options.depth_check_m > 0, and with `overrides` the
/// project's 2D hand labels. Throws semap::Error naming the folder when the depth check has no
/// depth maps, or the hand labels are of another label set than `labels`.
GtExportInputs ProjectExportInputs(const ProjectLayout& layout, const LabelSet& labels,
                                   cv::Size image_size, const GtExportOptions& options,
                                   const std::filesystem::path& depth_dir, bool overrides);

/// The labelled mesh an export of the project renders by default: the hand-labelled one
/// (`semap annotate --3d`, annotations/mesh_labels.ply) when the project has it, else the
/// semantic3d stage's.
std::filesystem::path ProjectExportMesh(const ProjectLayout& layout);

/// Per-frame labels, instances and depth rendered from the project's labelled mesh
/// (ProjectExportMesh) at the stage poses, the frames' hand labels overriding it:
/// PROJECT/export in export-gt's layout (semantic3d/gt_export.h), scored against the dataset's
/// ground truth when it has some. With a hand-labelled mesh that is the frames' ground truth;
/// with the semantic3d stage's, labels consistent across frames. The hand-labelled mesh and the
/// hand labels' files are part of the cache key (fingerprint), so labelling either re-runs it.
class ExportStage : public ConfiguredStage {
 public:
  explicit ExportStage(const PipelineConfig& config)
      : ConfiguredStage(config, {"export", "semantic3d", ProjectLayout::kGivenPosesKey}),
        options_(config.export_gt),
        label_set_(config.semantic3d.label_set),
        given_poses_(config.given_poses) {}
  std::string name() const override { return stage_names::kExport; }
  std::string description() const override {
    return "per-frame labels, instances and depth rendered from the labelled mesh (the "
           "hand-labelled one when there is one)";
  }
  nlohmann::json fingerprint(const Project* project) const override;
  std::vector<std::string> inputs() const override {
    return WithPoseInput({stage_names::kSemantic3d, stage_names::kDepth}, given_poses_);
  }
  StageRecord Run(StageContext& context) override;

 private:
  GtExportOptions options_;
  std::string label_set_;
  bool given_poses_;
};

}  // namespace semap
