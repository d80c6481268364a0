#pragma once

#include <CLI/CLI.hpp>

#include "fusion/rolling_tsdf.h"
#include "odometry/visual_odometry.h"
#include "stereo/disparity.h"
#include "synth/sequence.h"

namespace semap::app {

// Options shared by several subcommands, registered as command-line flags.
void AddStereoOptions(CLI::App& cmd, StereoOptions& options);
void AddOdometryOptions(CLI::App& cmd, OdometryOptions& options);
void AddSynthOptions(CLI::App& cmd, SynthOptions& options);
void AddFusionOptions(CLI::App& cmd, FusionOptions& options);

/// "A:B" (half-open), "A:" or "N" into [first, end); end = -1 means to the last frame.
std::pair<int, int> ParseFrameRange(const std::string& text);

}  // namespace semap::app
