#pragma once

#include "pipeline/odometry_stage.h"
#include "pipeline/pipeline_config.h"
#include "stereo/depth_sequence.h"

namespace semap {

/// Stereo depth for every readable frame with a right image: PROJECT/depth/%06d.pfm (metres)
/// and %06d.sigma.pfm, tested against the neighbouring frames' depth at the stage poses
/// (StagePoses) when depth_consistency is on, evaluated against ground-truth depth when the
/// dataset has it.
class DepthStage : public ConfiguredStage {
 public:
  explicit DepthStage(const PipelineConfig& config)
      : ConfiguredStage(config, {"stereo", "depth_consistency", ProjectLayout::kGivenPosesKey}),
        options_(config.stereo),
        consistency_(config.depth_consistency),
        given_poses_(config.given_poses) {}
  std::string name() const override { return stage_names::kDepth; }
  std::string description() const override { return "disparity by SGBM, metric depth maps"; }
  std::vector<std::string> inputs() const override {
    if (!consistency_.enabled()) return {stage_names::kCheck};
    return WithPoseInput({stage_names::kCheck}, given_poses_);
  }
  StageRecord Run(StageContext& context) override;
  /// The segments' own maps, renumbered, and the accuracy of all of them.
  bool mergeable() const override { return true; }
  StageRecord Merge(StageContext& context) override;

 private:
  StereoOptions options_;
  DepthConsistencyOptions consistency_;
  bool given_poses_;
};

}  // namespace semap
