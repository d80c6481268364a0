#pragma once
// The demo's map area (docs/scale.md): a short street and the drive back along it, run the way
// `semap workflow` runs a fleet, in this one process. Each drive runs as two segments on its given
// poses (`semap run --frames A:B --context C`), merged into the drive's project (`semap run
// --merge`); the two drives' projects then merge into one area (`semap run AREA --merge`).

#include <filesystem>

#include "core/progress.h"
#include "pipeline/pipeline_config.h"
#include "synth/sequence.h"

namespace semap::app {

/// Runs the area part of the demo into `dir`, on a street of the demo's world options `street`
/// (its first frames) with the stages of `config` (on the given poses), and prints each drive's
/// and the area's figures. Writes the same work as a Snakemake workflow into <dir>/workflow.
/// Every stage already run is reused.
void RunDemoArea(const SynthOptions& street, PipelineConfig config,
                 const std::filesystem::path& dir, Progress& progress);

}  // namespace semap::app
