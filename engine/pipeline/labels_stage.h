#pragma once

#include <filesystem>
#include <string>

#include "pipeline/stage.h"
#include "segmentation/label_sequence.h"

namespace semap {

/// Image labelling: the unary classifier of `semap train` and the image CRF on every frame,
/// PROJECT/labels/{index,color,scores}/%06d (io/frame_labels.h), scored against the dataset's
/// ground truth before and after the CRF. A model trained with 3D cues reads the depth stage's
/// maps (or the ground-truth depth with `gt_depth`).
class LabelsStage : public Stage {
 public:
  LabelsStage(std::filesystem::path model, LabelSequenceOptions options, bool gt_depth)
      : model_(std::move(model)), options_(std::move(options)), gt_depth_(gt_depth) {}
  std::string name() const override { return "labels"; }
  std::string description() const override {
    return "image labels: texton forest unaries and the contrast-sensitive CRF";
  }
  nlohmann::json options() const override;
  std::vector<std::string> inputs() const override { return {"check", "depth"}; }
  StageRecord Run(StageContext& context) override;

 private:
  std::filesystem::path model_;
  LabelSequenceOptions options_;
  bool gt_depth_;
};

}  // namespace semap
