#pragma once

#include "odometry/odometry_sequence.h"
#include "pipeline/stage.h"

namespace semap {

/// Stereo visual odometry over the whole dataset: PROJECT/odometry/poses.txt (KITTI format,
/// reference camera), scored against the dataset's poses when it has them.
class OdometryStage : public Stage {
 public:
  explicit OdometryStage(OdometryOptions options) : options_(std::move(options)) {}
  std::string name() const override { return "odometry"; }
  std::string description() const override {
    return "stereo visual odometry with windowed bundle adjustment";
  }
  nlohmann::json options() const override { return options_.ToJson(); }
  std::vector<std::string> inputs() const override { return {"check"}; }
  StageRecord Run(StageContext& context) override;

 private:
  OdometryOptions options_;
};

/// The poses later stages use: the dataset's own when `given` is true and it has them, else the
/// odometry stage's estimate. Throws semap::Error when neither exists.
std::vector<Pose> StagePoses(const Project& project, const Dataset& dataset, bool given);

}  // namespace semap
