#pragma once

#include "octree/octree_sequence.h"
#include "pipeline/stage.h"

namespace semap {

/// The semantic octree of the depth stage's maps (or the dataset's ground-truth depth) at the
/// stage poses (StagePoses), with the hierarchical CRF: PROJECT/octree/octree.ot (OctoMap),
/// octree.sot (Semap's semantic tree) and labelled_voxels.ply, scored against the synthetic
/// world when the dataset has one. Points are labelled from the labels stage's class scores when
/// the project has them (unless the options ask for ground-truth labels or name scores).
class OctreeStage : public Stage {
 public:
  /// `given_poses`: see StagePoses; `gt_depth`: insert the dataset's ground-truth depth.
  OctreeStage(OctreeSequenceOptions options, bool given_poses, bool gt_depth)
      : options_(std::move(options)), given_poses_(given_poses), gt_depth_(gt_depth) {}
  std::string name() const override { return "octree"; }
  std::string description() const override {
    return "semantic octree (OctoMap occupancy + class scores) with a hierarchical CRF";
  }
  nlohmann::json options() const override;
  std::vector<std::string> inputs() const override { return {"depth", "odometry"}; }
  std::vector<std::string> optional_inputs() const override { return {"labels"}; }
  StageRecord Run(StageContext& context) override;

 private:
  OctreeSequenceOptions options_;
  bool given_poses_;
  bool gt_depth_;
};

}  // namespace semap
