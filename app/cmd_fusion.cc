#include <cstdio>
#include <filesystem>

#include "cli_options.h"
#include "commands.h"
#include "core/error.h"
#include "fusion/fusion_sequence.h"
#include "io/dataset.h"
#include "io/project.h"
#include "terminal_progress.h"

namespace semap::app {
namespace fs = std::filesystem;

void AddFuseCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "fuse",
      "TSDF fusion of depth maps at known poses into a mesh: PROJECT/fusion/mesh.ply and the "
      "rolling grid's tiles in PROJECT/fusion/tiles");
  struct Args {
    std::string dataset, out, poses = "project", depth, frames = "0:";
    bool gt_depth = false;
    FusionSequenceOptions options;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("DATASET", args->dataset, "dataset (see 'semap info')")->required();
  cmd->add_option("--out", args->out, "project folder (writes PROJECT/fusion)")->required();
  cmd->add_option("--poses", args->poses, kPosesHelp)->capture_default_str();
  cmd->add_option("--depth", args->depth,
                  "folder of depth maps %06d.pfm (default: the project's depth stage)")
      ->check(CLI::ExistingDirectory);
  cmd->add_flag("--gt-depth", args->gt_depth, "fuse the dataset's ground-truth depth");
  cmd->add_option("--frames", args->frames, "frame range A:B (B exclusive)")->capture_default_str();
  AddFusionOptions(*cmd, args->options.fusion);
  cmd->callback([args] {
    const Dataset dataset = Dataset::Open(args->dataset);
    const fs::path project = args->out;
    std::tie(args->options.first_frame, args->options.end_frame) = ParseFrameRange(args->frames);
    const std::vector<Pose> poses = CommandPoses(args->poses, dataset, project);
    if (!args->depth.empty() && args->gt_depth) throw Error("give --depth or --gt-depth, not both");
    if (!args->depth.empty()) {
      args->options.depth_dir = args->depth;
    } else if (!args->gt_depth) {
      args->options.depth_dir = ProjectDepthDir(project, "--depth DIR or --gt-depth");
    }
    TerminalProgress progress;
    const FusionSequenceSummary s =
        FuseSequence(dataset, poses, args->options,
                     ProjectLayout(project).StageDir(stage_names::kFusion), progress);
    std::printf("%s\n", s.ToJson().dump(2).c_str());
  });
}

}  // namespace semap::app
