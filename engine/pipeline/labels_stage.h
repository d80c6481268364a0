#pragma once

#include <filesystem>

#include "pipeline/pipeline_config.h"
#include "segmentation/label_sequence.h"

namespace semap {

/// Image labelling: the unary classifier of `semap train` (PipelineConfig::label_model) and the
/// image CRF on every frame, PROJECT/labels/{index,color,scores}/%06d (io/frame_labels.h),
/// scored against the dataset's ground truth before and after the CRF. A model trained with 3D
/// cues reads the depth stage's maps (or the ground-truth depth with gt_depth).
class LabelsStage : public ConfiguredStage {
 public:
  explicit LabelsStage(const PipelineConfig& config)
      : ConfiguredStage(config, {"label_model", "labelling", "gt_depth"}),
        model_(config.label_model),
        options_(config.labelling),
        gt_depth_(config.gt_depth) {}
  std::string name() const override { return stage_names::kLabels; }
  std::string description() const override {
    return "image labels: unary classifier (texton forest or network) and the contrast-sensitive "
           "CRF";
  }
  nlohmann::json fingerprint(const Project* /*project*/) const override {
    return FileFingerprint(model_);
  }
  std::vector<std::string> inputs() const override {
    return {stage_names::kCheck, stage_names::kDepth};
  }
  StageRecord Run(StageContext& context) override;
  /// The segments' own frames' labels, renumbered, and their confusion matrices added.
  bool mergeable() const override { return true; }
  StageRecord Merge(StageContext& context) override;

 private:
  StageRecord Record(const LabelSequenceSummary& s) const;

  std::filesystem::path model_;
  LabelSequenceOptions options_;
  bool gt_depth_;
};

}  // namespace semap
