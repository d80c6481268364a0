#pragma once

#include "octree/octree_sequence.h"
#include "pipeline/odometry_stage.h"
#include "pipeline/pipeline_config.h"

namespace semap {

/// The semantic octree of the depth stage's maps (or the dataset's ground-truth depth) at the
/// stage poses (StagePoses), with the hierarchical CRF: PROJECT/octree/octree.ot (OctoMap),
/// octree.sot (Semap's semantic tree) and labelled_voxels.ply, scored against the synthetic
/// world when the dataset has one. Points are labelled from the labels stage's class scores when
/// the project has them (unless the options ask for ground-truth labels).
class OctreeStage : public ConfiguredStage {
 public:
  explicit OctreeStage(const PipelineConfig& config)
      : ConfiguredStage(config, {"octree", ProjectLayout::kGivenPosesKey, "gt_depth"}),
        options_(config.octree),
        given_poses_(config.given_poses),
        gt_depth_(config.gt_depth) {}
  std::string name() const override { return stage_names::kOctree; }
  std::string description() const override {
    return "semantic octree (OctoMap occupancy + class scores) with a hierarchical CRF";
  }
  std::vector<std::string> inputs() const override {
    return WithPoseInput({stage_names::kDepth}, given_poses_);
  }
  std::vector<std::string> optional_inputs() const override { return {stage_names::kLabels}; }
  StageRecord Run(StageContext& context) override { return Build(context, {}); }
  /// The segments' trees added (SemanticOctree::Add), then the CRF and the evaluation.
  bool mergeable() const override { return true; }
  StageRecord Merge(StageContext& context) override;

 private:
  StageRecord Build(StageContext& context, std::vector<std::filesystem::path> merge_trees) const;
  OctreeSequenceOptions options_;
  bool given_poses_;
  bool gt_depth_;
};

}  // namespace semap
