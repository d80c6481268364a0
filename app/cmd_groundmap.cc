#include <cstdio>
#include <filesystem>

#include "cli_options.h"
#include "commands.h"
#include "core/error.h"
#include "groundmap/groundmap_sequence.h"
#include "io/dataset.h"
#include "io/project.h"
#include "terminal_progress.h"

namespace semap::app {
namespace fs = std::filesystem;

void AddGroundmapCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "groundmap",
      "Overhead semantic map of the ground plane from the frames' labels at known poses, with "
      "the map CRF: PROJECT/groundmap/map.png + map.pgw + map.json, confidence.png, "
      "overview.png; scored by back-projection when the dataset has ground-truth labels, and "
      "from above against a synthetic world's labels (evaluation.json top_down, "
      "top_down_truth.png)");
  struct Args {
    ProjectArgs in;
    std::string depth, labels = "auto";
    GroundMapSequenceOptions options;
  };
  auto args = std::make_shared<Args>();
  AddProjectArgs(*cmd, args->in, "project folder (writes PROJECT/groundmap)");
  cmd->add_option("--depth", args->depth,
                  "depth maps %06d.pfm for the depth vote and --height stereo (default: the "
                  "project's depth stage)")
      ->check(CLI::ExistingDirectory);
  AddGroundmapOptions(*cmd, args->options, args->labels, "");
  cmd->callback([args] {
    const fs::path project = args->in.project;
    const Dataset dataset = OpenCommandDataset(project, args->in.dataset);
    std::tie(args->options.first_frame, args->options.end_frame) = ParseFrameRange(args->in.frames);
    const std::vector<Pose> poses = CommandPoses(args->in.poses, dataset, project);
    args->options.labels = ResolveLabelSource(args->labels, project, dataset);
    // Depth maps: --depth, else the project's depth stage. Without either the depth vote reads
    // the dataset's ground-truth depth (or says what it misses); the stereo height cannot.
    if (!args->depth.empty()) {
      args->options.depth_dir = fs::path(args->depth);
    } else if (Project::Exists(project) && Project::Open(project).Has(stage_names::kDepth)) {
      args->options.depth_dir = ProjectLayout(project).DepthDir();
    } else if (args->options.height == GroundMapSequenceOptions::Height::kStereo) {
      throw Error(project, "has no depth stage for --height stereo; give --depth DIR");
    }
    TerminalProgress progress;
    const GroundMapSequenceSummary s = BuildGroundMapSequence(
        dataset, poses, args->options, ProjectLayout(project).GroundMapDir(), progress);
    nlohmann::json brief = s.ToJson();
    // The full confusion matrices are in evaluation.json; print the headline figures only.
    if (brief["top_down"].is_object()) brief["top_down"].erase("confusion");
    if (s.evaluation.contains("after_crf")) {
      brief["evaluation"] = {{"before_crf", s.evaluation["before_crf"]["summary"]},
                             {"after_crf", s.evaluation["after_crf"]["summary"]}};
    }
    std::printf("%s\n", brief.dump(2).c_str());
  });
}

}  // namespace semap::app
