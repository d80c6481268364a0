#include "pipeline/default_pipeline.h"

#include "pipeline/check_stage.h"
#include "pipeline/depth_stage.h"
#include "pipeline/export_stage.h"
#include "pipeline/fusion_stage.h"
#include "pipeline/groundmap_stage.h"
#include "pipeline/labels_stage.h"
#include "pipeline/octree_stage.h"
#include "pipeline/odometry_stage.h"
#include "pipeline/recursive_stage.h"
#include "pipeline/semantic3d_stage.h"

namespace semap {

Pipeline MakeDefaultPipeline(const PipelineConfig& requested) {
  // Models by absolute path: the manifest records them, and a later run (the viewer's) may
  // start in another folder.
  PipelineConfig config = requested;
  for (std::string* model : {&config.label_model, &config.recursive_model}) {
    if (!model->empty()) *model = std::filesystem::absolute(*model).lexically_normal().string();
  }
  Pipeline pipeline;
  pipeline.Add(std::make_unique<CheckStage>());
  // Odometry first: the depth stage's multi-view test reads its poses.
  pipeline.Add(std::make_unique<OdometryStage>(config));
  pipeline.Add(std::make_unique<DepthStage>(config));
  if (!config.label_model.empty()) pipeline.Add(std::make_unique<LabelsStage>(config));
  pipeline.Add(std::make_unique<FusionStage>(config));
  pipeline.Add(std::make_unique<OctreeStage>(config));
  pipeline.Add(std::make_unique<Semantic3dStage>(config));
  pipeline.Add(std::make_unique<ExportStage>(config));
  pipeline.Add(std::make_unique<GroundmapStage>(config));
  if (!config.recursive_model.empty()) pipeline.Add(std::make_unique<RecursiveStage>(config));
  return pipeline;
}

}  // namespace semap
