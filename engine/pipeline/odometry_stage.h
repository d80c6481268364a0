#pragma once

#include "odometry/odometry_sequence.h"
#include "pipeline/pipeline_config.h"

namespace semap {

/// Stereo visual odometry over the whole dataset: PROJECT/odometry/poses.txt (KITTI format,
/// reference camera), scored against the dataset's poses when it has them.
class OdometryStage : public ConfiguredStage {
 public:
  explicit OdometryStage(const PipelineConfig& config)
      : ConfiguredStage(config, {"odometry"}), options_(config.odometry) {}
  std::string name() const override { return stage_names::kOdometry; }
  std::string description() const override {
    return "stereo visual odometry with windowed bundle adjustment";
  }
  std::vector<std::string> inputs() const override { return {stage_names::kCheck}; }
  StageRecord Run(StageContext& context) override;

 private:
  OdometryOptions options_;
};

/// A stage's inputs `inputs` plus the odometry stage when the stage poses come from it (not
/// `given`).
inline std::vector<std::string> WithPoseInput(std::vector<std::string> inputs, bool given) {
  if (!given) inputs.push_back(stage_names::kOdometry);
  return inputs;
}

/// The poses later stages use (PoseSource): the dataset's own when `given` is true, else the
/// odometry stage's estimate. Throws semap::Error when that source has none.
std::vector<Pose> StagePoses(const Project& project, const Dataset& dataset, bool given);

}  // namespace semap
