#pragma once

#include <filesystem>

#include "pipeline/stage.h"
#include "recursive/recursive_labeller.h"

namespace semap {

/// The online recursive labeller (engine/recursive) with a model from `semap train-recursive`:
/// PROJECT/recursive/{index,color,scores}/%06d (object4; io/frame_labels.h) and summary.json, on
/// the depth stage's maps (or the dataset's ground-truth depth) at the stage poses; the odometry
/// stage's failures are lost frames (single-frame fallback). Added to `semap run` only when a
/// model is given.
class RecursiveStage : public Stage {
 public:
  RecursiveStage(std::filesystem::path model, RecursiveOptions options, bool given_poses,
                 bool gt_depth)
      : model_(std::move(model)),
        options_(std::move(options)),
        given_poses_(given_poses),
        gt_depth_(gt_depth) {}
  std::string name() const override { return "recursive"; }
  std::string description() const override {
    return "online recursive labelling (objects vs ground, building, vegetation) on an MST";
  }
  nlohmann::json options() const override;
  std::vector<std::string> inputs() const override { return {"depth", "odometry"}; }
  StageRecord Run(StageContext& context) override;

 private:
  std::filesystem::path model_;
  RecursiveOptions options_;
  bool given_poses_;
  bool gt_depth_;
};

}  // namespace semap
