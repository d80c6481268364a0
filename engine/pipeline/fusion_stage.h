#pragma once

#include "fusion/fusion_sequence.h"
#include "pipeline/stage.h"

namespace semap {

/// TSDF fusion of the depth stage's maps (or the dataset's ground-truth depth) at the stage
/// poses (StagePoses): PROJECT/fusion/mesh.ply and PROJECT/fusion/tiles/, scored against the
/// synthetic world's mesh when the dataset has one.
class FusionStage : public Stage {
 public:
  /// `given_poses`: see StagePoses; `gt_depth`: fuse the dataset's ground-truth depth.
  FusionStage(FusionOptions options, bool given_poses, bool gt_depth)
      : options_(std::move(options)), given_poses_(given_poses), gt_depth_(gt_depth) {}
  std::string name() const override { return "fusion"; }
  std::string description() const override {
    return "TSDF fusion in a rolling grid of tiles, mesh by marching tetrahedra or cubes";
  }
  nlohmann::json options() const override;
  std::vector<std::string> inputs() const override { return {"depth", "odometry"}; }
  StageRecord Run(StageContext& context) override;

 private:
  FusionOptions options_;
  bool given_poses_;
  bool gt_depth_;
};

}  // namespace semap
