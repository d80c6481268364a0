#pragma once

#include "pipeline/pipeline.h"
#include "pipeline/pipeline_config.h"

namespace semap {

/// The stages of `semap run`, in dependency order; the labels and recursive stages only when
/// the config names their models.
Pipeline MakeDefaultPipeline(const PipelineConfig& config);

}  // namespace semap
