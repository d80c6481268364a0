#include "pipeline/default_pipeline.h"

#include "pipeline/check_stage.h"
#include "pipeline/depth_stage.h"
#include "pipeline/fusion_stage.h"
#include "pipeline/odometry_stage.h"

namespace semap {

Pipeline MakeDefaultPipeline(const PipelineConfig& config) {
  Pipeline pipeline;
  pipeline.Add(std::make_unique<CheckStage>());
  pipeline.Add(std::make_unique<DepthStage>(config.stereo));
  pipeline.Add(std::make_unique<OdometryStage>(config.odometry));
  pipeline.Add(std::make_unique<FusionStage>(config.fusion, config.given_poses, config.gt_depth));
  return pipeline;
}

}  // namespace semap
