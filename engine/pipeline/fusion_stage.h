#pragma once

#include "fusion/fusion_sequence.h"
#include "pipeline/pipeline_config.h"

namespace semap {

/// TSDF fusion of the depth stage's maps (or the dataset's ground-truth depth) at the stage
/// poses (StagePoses): PROJECT/fusion/mesh.ply and PROJECT/fusion/tiles/, scored against the
/// synthetic world's mesh when the dataset has one.
class FusionStage : public ConfiguredStage {
 public:
  explicit FusionStage(const PipelineConfig& config)
      : ConfiguredStage(config, {"fusion", ProjectLayout::kGivenPosesKey, "gt_depth"}),
        options_(config.fusion),
        given_poses_(config.given_poses),
        gt_depth_(config.gt_depth) {}
  std::string name() const override { return stage_names::kFusion; }
  std::string description() const override {
    return "TSDF fusion in a rolling grid of tiles, mesh by marching tetrahedra or cubes";
  }
  std::vector<std::string> inputs() const override {
    return {stage_names::kDepth, stage_names::kOdometry};
  }
  StageRecord Run(StageContext& context) override;

 private:
  FusionOptions options_;
  bool given_poses_;
  bool gt_depth_;
};

}  // namespace semap
