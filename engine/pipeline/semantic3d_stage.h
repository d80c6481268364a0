#pragma once

#include <string>

#include "pipeline/odometry_stage.h"
#include "pipeline/pipeline_config.h"
#include "semantic3d/semantic3d_sequence.h"

namespace semap {

/// The labelled 3D model: the fusion stage's mesh labelled from the frames' labels at the stage
/// poses (StagePoses), by face vote or the mesh CRF: PROJECT/semantic3d/labelled_mesh.ply,
/// scored against the dataset's ground truth when it has some. The frame labels follow
/// PipelineConfig::mesh_labels (ResolveLabelSource).
class Semantic3dStage : public ConfiguredStage {
 public:
  explicit Semantic3dStage(const PipelineConfig& config)
      : ConfiguredStage(config, {"semantic3d", "mesh_labels", ProjectLayout::kGivenPosesKey}),
        options_(config.semantic3d),
        labels_(config.mesh_labels),
        given_poses_(config.given_poses) {}
  std::string name() const override { return stage_names::kSemantic3d; }
  std::string description() const override {
    return "labelled mesh: face votes or a CRF on the mesh vertices from the frames' labels";
  }
  std::vector<std::string> inputs() const override {
    return WithPoseInput({stage_names::kFusion}, given_poses_);
  }
  std::vector<std::string> optional_inputs() const override { return {stage_names::kLabels}; }
  StageRecord Run(StageContext& context) override;

 private:
  Semantic3dOptions options_;
  std::string labels_;
  bool given_poses_;
};

}  // namespace semap
