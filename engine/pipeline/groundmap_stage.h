#pragma once

#include <string>

#include "groundmap/groundmap_sequence.h"
#include "pipeline/odometry_stage.h"
#include "pipeline/pipeline_config.h"

namespace semap {

/// The overhead ground map: the frames' labels (ResolveLabelSource with
/// PipelineConfig::groundmap_labels: the labels stage's folder, else the dataset's ground
/// truth) voted onto the ground plane at the stage poses (StagePoses), then the map CRF:
/// PROJECT/groundmap/map.png with its georeference, scored by back-projection when the dataset
/// has ground-truth labels. Without any frame labels the stage records that it was skipped. The
/// depth vote (the default) and the camera height "stereo" read the depth stage's maps.
class GroundmapStage : public ConfiguredStage {
 public:
  explicit GroundmapStage(const PipelineConfig& config)
      : ConfiguredStage(config, {"groundmap", "groundmap_labels", ProjectLayout::kGivenPosesKey}),
        options_(config.groundmap),
        labels_(config.groundmap_labels),
        given_poses_(config.given_poses) {}
  std::string name() const override { return stage_names::kGroundmap; }
  std::string description() const override {
    return "overhead semantic map of the ground plane: per-cell votes of the labelled pixels "
           "and a Potts CRF";
  }
  std::vector<std::string> inputs() const override {
    return WithPoseInput({stage_names::kDepth}, given_poses_);
  }
  std::vector<std::string> optional_inputs() const override { return {stage_names::kLabels}; }
  StageRecord Run(StageContext& context) override { return Build(context, {}); }
  /// The segments' vote tiles added, then the CRF and the evaluation of the whole map.
  bool mergeable() const override { return true; }
  StageRecord Merge(StageContext& context) override;

 private:
  StageRecord Build(StageContext& context, std::vector<std::filesystem::path> merge_votes) const;
  GroundMapSequenceOptions options_;
  std::string labels_;
  bool given_poses_;
};

}  // namespace semap
