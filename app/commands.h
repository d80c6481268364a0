#pragma once
// Each subcommand of `semap` registers itself on the CLI11 app; its callback throws
// semap::Error for bad input, which main() turns into a message and exit code 1.

#include <CLI/CLI.hpp>

namespace semap::app {

void AddInfoCommand(CLI::App& app);
void AddSynthCommand(CLI::App& app);
void AddRunCommand(CLI::App& app);
void AddDemoCommand(CLI::App& app);
void AddDepthCommand(CLI::App& app);
void AddEvalDepthCommand(CLI::App& app);
void AddOdometryCommand(CLI::App& app);
void AddEvalOdometryCommand(CLI::App& app);
void AddFuseCommand(CLI::App& app);

}  // namespace semap::app
