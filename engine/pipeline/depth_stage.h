#pragma once

#include "pipeline/pipeline_config.h"
#include "stereo/depth_sequence.h"

namespace semap {

/// Stereo depth for every readable frame with a right image: PROJECT/depth/%06d.pfm (metres),
/// evaluated against ground-truth depth when the dataset has it.
class DepthStage : public ConfiguredStage {
 public:
  explicit DepthStage(const PipelineConfig& config)
      : ConfiguredStage(config, {"stereo"}), options_(config.stereo) {}
  std::string name() const override { return stage_names::kDepth; }
  std::string description() const override { return "disparity by SGBM, metric depth maps"; }
  std::vector<std::string> inputs() const override { return {stage_names::kCheck}; }
  StageRecord Run(StageContext& context) override;

 private:
  StereoOptions options_;
};

}  // namespace semap
