#pragma once

#include "pipeline/stage.h"
#include "stereo/depth_sequence.h"

namespace semap {

/// Stereo depth for every readable frame with a right image: PROJECT/depth/%06d.pfm (metres),
/// evaluated against ground-truth depth when the dataset has it.
class DepthStage : public Stage {
 public:
  explicit DepthStage(StereoOptions options) : options_(std::move(options)) {}
  std::string name() const override { return "depth"; }
  std::string description() const override { return "disparity by SGBM, metric depth maps"; }
  nlohmann::json options() const override { return options_.ToJson(); }
  std::vector<std::string> inputs() const override { return {"check"}; }
  StageRecord Run(StageContext& context) override;

 private:
  StereoOptions options_;
};

}  // namespace semap
