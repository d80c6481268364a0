#pragma once

#include "pipeline/pipeline.h"
#include "stereo/disparity.h"

namespace semap {

/// Options of every stage of `semap run`, each with documented defaults.
struct PipelineConfig {
  StereoOptions stereo;
};

/// The stages of `semap run`, in dependency order.
Pipeline MakeDefaultPipeline(const PipelineConfig& config);

}  // namespace semap
