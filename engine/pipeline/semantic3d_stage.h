#pragma once

#include <string>

#include "pipeline/stage.h"
#include "semantic3d/semantic3d_sequence.h"

namespace semap {

/// The labelled 3D model: the fusion stage's mesh labelled from the frames' labels at the stage
/// poses (StagePoses), by face vote or the mesh CRF: PROJECT/semantic3d/labelled_mesh.ply,
/// scored against the dataset's ground truth when it has some.
class Semantic3dStage : public Stage {
 public:
  /// `labels`: see ResolveLabelSource ("auto" by default); `given_poses`: see StagePoses.
  Semantic3dStage(Semantic3dOptions options, std::string labels, bool given_poses)
      : options_(std::move(options)), labels_(std::move(labels)), given_poses_(given_poses) {}
  std::string name() const override { return "semantic3d"; }
  std::string description() const override {
    return "labelled mesh: face votes or a CRF on the mesh vertices from the frames' labels";
  }
  nlohmann::json options() const override;
  std::vector<std::string> inputs() const override { return {"fusion", "odometry"}; }
  std::vector<std::string> optional_inputs() const override { return {"labels"}; }
  StageRecord Run(StageContext& context) override;

 private:
  Semantic3dOptions options_;
  std::string labels_;
  bool given_poses_;
};

}  // namespace semap
