#pragma once

#include <filesystem>

#include "pipeline/odometry_stage.h"
#include "pipeline/pipeline_config.h"
#include "recursive/recursive_labeller.h"
#include "recursive/recursive_sequence.h"

namespace semap {

/// The online recursive labeller (engine/recursive) with a model from `semap train-recursive`
/// (PipelineConfig::recursive_model): PROJECT/recursive/{index,color,scores}/%06d (object4;
/// io/frame_labels.h) and summary.json, on the depth stage's maps (or the dataset's ground-truth
/// depth) at the stage poses; the odometry stage's failures are lost frames (single-frame
/// fallback). Added to `semap run` only when a model is given.
class RecursiveStage : public ConfiguredStage {
 public:
  explicit RecursiveStage(const PipelineConfig& config)
      : ConfiguredStage(
            config, {"recursive_model", "recursive", ProjectLayout::kGivenPosesKey, "gt_depth"}),
        model_(config.recursive_model),
        options_(config.recursive),
        given_poses_(config.given_poses),
        gt_depth_(config.gt_depth) {}
  std::string name() const override { return stage_names::kRecursive; }
  std::string description() const override {
    return "online recursive labelling (objects vs ground, building, vegetation) on an MST";
  }
  nlohmann::json fingerprint(const Project* /*project*/) const override {
    return FileFingerprint(model_);
  }
  std::vector<std::string> inputs() const override {
    return WithPoseInput({stage_names::kDepth}, given_poses_);
  }
  StageRecord Run(StageContext& context) override;
  /// The segments' own frames' labels, renumbered, and their evaluations added.
  bool mergeable() const override { return true; }
  StageRecord Merge(StageContext& context) override;

 private:
  std::filesystem::path model_;
  RecursiveOptions options_;
  bool given_poses_;
  bool gt_depth_;
  StageRecord Record(const RecursiveRunSummary& s) const;
};

}  // namespace semap
