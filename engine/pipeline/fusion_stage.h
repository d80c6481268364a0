#pragma once

#include "fusion/fusion_sequence.h"
#include "pipeline/odometry_stage.h"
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
    return WithPoseInput({stage_names::kDepth}, given_poses_);
  }
  StageRecord Run(StageContext& context) override { return Build(context, {}); }
  /// The segments' tiles added (TsdfVolume::Add), then meshed and scored as one.
  bool mergeable() const override { return true; }
  StageRecord Merge(StageContext& context) override;

 private:
  StageRecord Build(StageContext& context, std::vector<std::filesystem::path> merge_tiles) const;
  FusionOptions options_;
  bool given_poses_;
  bool gt_depth_;
};

}  // namespace semap
