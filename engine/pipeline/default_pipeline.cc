#include "pipeline/default_pipeline.h"

#include "pipeline/check_stage.h"
#include "pipeline/depth_stage.h"
#include "pipeline/odometry_stage.h"

namespace semap {

Pipeline MakeDefaultPipeline(const PipelineConfig& config) {
  Pipeline pipeline;
  pipeline.Add(std::make_unique<CheckStage>());
  pipeline.Add(std::make_unique<DepthStage>(config.stereo));
  pipeline.Add(std::make_unique<OdometryStage>(config.odometry));
  return pipeline;
}

}  // namespace semap
