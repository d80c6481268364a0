#include "pipeline/default_pipeline.h"

#include "pipeline/check_stage.h"
#include "pipeline/depth_stage.h"
#include "pipeline/fusion_stage.h"
#include "pipeline/groundmap_stage.h"
#include "pipeline/labels_stage.h"
#include "pipeline/octree_stage.h"
#include "pipeline/odometry_stage.h"
#include "pipeline/recursive_stage.h"
#include "pipeline/semantic3d_stage.h"

namespace semap {

Pipeline MakeDefaultPipeline(const PipelineConfig& config) {
  Pipeline pipeline;
  pipeline.Add(std::make_unique<CheckStage>());
  pipeline.Add(std::make_unique<DepthStage>(config.stereo));
  if (!config.label_model.empty()) {
    pipeline.Add(
        std::make_unique<LabelsStage>(config.label_model, config.labelling, config.gt_depth));
  }
  pipeline.Add(std::make_unique<OdometryStage>(config.odometry));
  pipeline.Add(std::make_unique<FusionStage>(config.fusion, config.given_poses, config.gt_depth));
  pipeline.Add(std::make_unique<OctreeStage>(config.octree, config.given_poses, config.gt_depth));
  pipeline.Add(
      std::make_unique<Semantic3dStage>(config.semantic3d, config.mesh_labels, config.given_poses));
  pipeline.Add(std::make_unique<GroundmapStage>(config.groundmap, config.groundmap_labels,
                                                config.given_poses));
  if (!config.recursive_model.empty()) {
    pipeline.Add(std::make_unique<RecursiveStage>(config.recursive_model, config.recursive,
                                                  config.given_poses, config.gt_depth));
  }
  return pipeline;
}

}  // namespace semap
