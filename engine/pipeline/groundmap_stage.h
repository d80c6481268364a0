#pragma once

#include <string>

#include "groundmap/groundmap_sequence.h"
#include "pipeline/stage.h"

namespace semap {

/// The overhead ground map: the frames' labels (ResolveLabelSource: the labels stage's
/// folder, else the dataset's ground truth) voted onto the ground plane at the stage poses
/// (StagePoses), then the map CRF: PROJECT/groundmap/map.png with its georeference, scored by
/// back-projection when the dataset has ground-truth labels. Without any frame labels the stage
/// records that it was skipped. The camera height "stereo" reads the depth stage's maps.
class GroundmapStage : public Stage {
 public:
  /// `labels`: "auto", "gt", "project" or a folder; `given_poses`: see StagePoses.
  GroundmapStage(GroundMapSequenceOptions options, std::string labels, bool given_poses)
      : options_(std::move(options)), labels_(std::move(labels)), given_poses_(given_poses) {}
  std::string name() const override { return "groundmap"; }
  std::string description() const override {
    return "overhead semantic map of the ground plane: per-cell votes of the labelled pixels "
           "and a Potts CRF";
  }
  nlohmann::json options() const override;
  std::vector<std::string> inputs() const override { return {"depth", "odometry"}; }
  std::vector<std::string> optional_inputs() const override { return {"labels"}; }
  StageRecord Run(StageContext& context) override;

 private:
  GroundMapSequenceOptions options_;
  std::string labels_;
  bool given_poses_;
};

}  // namespace semap
