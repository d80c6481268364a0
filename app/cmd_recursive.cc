// train-recursive, recursive: the online recursive labeller (engine/recursive).
#include <cstdio>
#include <filesystem>
#include <set>

#include "cli_options.h"
#include "commands.h"
#include "core/error.h"
#include "io/dataset.h"
#include "io/kitti.h"
#include "io/project.h"
#include "recursive/recursive_sequence.h"
#include "terminal_progress.h"

namespace semap::app {
namespace fs = std::filesystem;

void AddTrainRecursiveCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "train-recursive",
      "Train the recursive labeller's k-NN model (objects vs ground, building, vegetation) on a "
      "dataset with ground-truth labels and depth");
  struct Args {
    std::string dataset, model, depth, features = "all", frames = "0:";
    bool no_tune = false;
    RecursiveTrainOptions options;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("DATASET", args->dataset, "dataset with ground-truth labels")->required();
  cmd->add_option("--model", args->model, "model file to write")->required();
  cmd->add_option("--depth", args->depth,
                  "folder of depth maps %06d.pfm (default: the dataset's ground-truth depth)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--features", args->features, "feature set: all | image | 3d")
      ->capture_default_str();
  cmd->add_option("--k", args->options.k, "neighbours of the k-NN")->capture_default_str();
  cmd->add_option("--frames", args->frames, "frame range A:B (B exclusive)")->capture_default_str();
  cmd->add_option("--step", args->options.step, "every N-th frame")->capture_default_str();
  cmd->add_flag("--no-tune", args->no_tune,
                "keep the default pairwise weights instead of the grid search");
  AddRecursiveOptions(*cmd, args->options.labeller, "");
  cmd->callback([args] {
    const Dataset dataset = Dataset::Open(args->dataset);
    args->options.feature_set = ParseFeatureSet(args->features);
    args->options.tune_pairwise = !args->no_tune;
    std::tie(args->options.first_frame, args->options.end_frame) = ParseFrameRange(args->frames);
    RecursiveDepthSource depth;
    if (!args->depth.empty()) depth.dir = args->depth;
    TerminalProgress progress;
    nlohmann::json report;
    const RecursiveModel model =
        TrainRecursiveModel(dataset, depth, args->options, report, progress);
    model.Save(args->model);
    std::printf("%s\n", report.dump(2).c_str());
  });
}

void AddRecursiveCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "recursive",
      "Label a sequence with the recursive labeller: OUT/index/%06d.png (object4), "
      "OUT/color/%06d.png, OUT/scores/%06d.npz (marginals), summary.json (single-frame vs "
      "recursive scores with ground truth)");
  struct Args {
    std::string dataset, model, out, depth, poses, frames = "0:";
    bool single_frame = false, no_marginals = false;
    std::vector<int> lost;
    RecursiveOptions options;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("DATASET", args->dataset, "dataset to label")->required();
  cmd->add_option("--model", args->model, "model of `semap train-recursive`")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "output folder")->required();
  cmd->add_option("--depth", args->depth,
                  "folder of depth maps %06d.pfm (default: the dataset's ground-truth depth)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--poses", args->poses,
                  "KITTI poses of the reference camera (default: the dataset's; none: every "
                  "frame alone)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--lost", args->lost, "frames whose pose is an odometry failure");
  cmd->add_option("--frames", args->frames, "frame range A:B (B exclusive)")->capture_default_str();
  cmd->add_flag("--no-marginals", args->no_marginals, "skip the marginals, scores/%06d.npz");
  AddRecursiveOptions(*cmd, args->options, "");
  cmd->callback([args] {
    const Dataset dataset = Dataset::Open(args->dataset);
    const RecursiveModel model = RecursiveModel::Load(args->model);
    RecursiveRunOptions run;
    run.labeller = args->options;
    run.write_marginals = !args->no_marginals;
    std::tie(run.first_frame, run.end_frame) = ParseFrameRange(args->frames);
    RecursiveDepthSource depth;
    if (!args->depth.empty()) depth.dir = args->depth;
    std::vector<Pose> poses;
    if (!args->poses.empty()) {
      poses = PoseSource{args->poses}.Resolve(nullptr, &dataset);
    } else if (dataset.has_poses()) {
      poses = dataset.poses();
    }
    const std::set<int> lost(args->lost.begin(), args->lost.end());
    TerminalProgress progress;
    const RecursiveRunSummary s =
        RunRecursiveLabelling(dataset, model, depth, poses, lost, run, args->out, progress);
    std::printf("%s\n", s.ToJson().dump(2).c_str());
  });
}

}  // namespace semap::app
