#include <cstdio>

#include "cli_options.h"
#include "commands.h"
#include "synth/sequence.h"
#include "terminal_progress.h"

namespace semap::app {

void AddSynthCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "synth",
      "Generate a synthetic street: stereo images with exact ground truth (labels, "
      "instances, depth, poses, world mesh) in the KITTI layout");
  auto options = std::make_shared<SynthOptions>();
  auto out = std::make_shared<std::string>();
  AddSynthOptions(*cmd, *options);
  cmd->add_option("--out", *out, "output folder")->required();
  cmd->callback([options, out] {
    options->Check();
    TerminalProgress progress;
    const SynthSummary summary = WriteSynthSequence(*options, *out, progress);
    std::printf("%s\n", summary.BriefReport().c_str());
  });
}

}  // namespace semap::app
