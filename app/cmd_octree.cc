#include <cstdio>
#include <filesystem>

#include "cli_options.h"
#include "commands.h"
#include "core/error.h"
#include "io/dataset.h"
#include "io/frame_labels.h"
#include "io/project.h"
#include "octree/octree_sequence.h"
#include "terminal_progress.h"

namespace semap::app {
namespace fs = std::filesystem;

void AddOctreeOptions(CLI::App& cmd, OctreeSequenceOptions& options) {
  cmd.add_option("--octree-resolution", options.octree.resolution_m, "leaf side, metres")
      ->capture_default_str();
  cmd.add_option("--octree-max-range", options.octree.max_range_m,
                 "rays beyond this only free space, metres (<= 0: unlimited)")
      ->capture_default_str();
  cmd.add_option("--octree-stride", options.stride, "every N-th depth pixel row and column")
      ->capture_default_str();
  cmd.add_option("--octree-max-depth", options.max_depth_m,
                 "depth pixels beyond this are not inserted, metres")
      ->capture_default_str();
  cmd.add_flag("--octree-gt-labels", options.gt_labels,
               "label points by the dataset's ground-truth labels (one-hot)");
  cmd.add_flag("!--octree-no-crf", options.run_crf, "skip the hierarchical CRF");
  cmd.add_option("--octree-clique-depths", options.crf.clique_depths,
                 "depths of the internal nodes forming Robust P^N cliques (16 = leaves)")
      ->capture_default_str();
  cmd.add_option("--octree-gamma", options.crf.gamma_per_leaf,
                 "Robust P^N gamma_max per leaf of a clique")
      ->capture_default_str();
  cmd.add_option("--octree-truncation", options.crf.truncation_ratio,
                 "Robust P^N truncation Q as a fraction of the clique")
      ->capture_default_str();
}

void AddOctreeCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "octree",
      "Semantic octree of depth maps (or LiDAR scans) at known poses, with the hierarchical "
      "CRF: PROJECT/octree/octree.ot (OctoMap), octree.sot, labelled_voxels.ply");
  struct Args {
    ProjectArgs in;
    std::string depth, scores, labels;
    bool gt_depth = false;
    OctreeSequenceOptions options;
  };
  auto args = std::make_shared<Args>();
  AddProjectArgs(*cmd, args->in, "project folder (writes PROJECT/octree)");
  cmd->add_option("--depth", args->depth,
                  "folder of depth maps %06d.pfm (default: the project's depth stage)")
      ->check(CLI::ExistingDirectory);
  cmd->add_flag("--gt-depth", args->gt_depth, "insert the dataset's ground-truth depth");
  cmd->add_flag("--lidar", args->options.lidar,
                "insert the dataset's velodyne scans instead of depth maps");
  cmd->add_option("--scores", args->scores,
                  "folder of per-pixel class scores %06d.npz / .npy (io/class_scores.h)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--labels", args->labels,
                  "label points from a frame-label source: gt | project | annotations (hand "
                  "labels: frames without insert occupancy only) | a labels folder");
  AddOctreeOptions(*cmd, args->options);
  cmd->callback([args] {
    const fs::path project = args->in.project;
    const Dataset dataset = OpenCommandDataset(project, args->in.dataset);
    std::tie(args->options.first_frame, args->options.end_frame) = ParseFrameRange(args->in.frames);
    const std::vector<Pose> poses = CommandPoses(args->in.poses, dataset, project);
    const int sources = !args->depth.empty() + args->gt_depth + args->options.lidar;
    if (sources > 1) throw Error("give one of --depth, --gt-depth and --lidar");
    if (!args->scores.empty()) args->options.scores_dir = args->scores;
    if (!args->labels.empty()) {
      args->options.labels = ResolveLabelSource(args->labels, project, dataset);
    }
    if (!args->depth.empty()) {
      args->options.depth_dir = args->depth;
    } else if (sources == 0) {
      args->options.depth_dir = ProjectDepthDir(project, "--depth DIR, --gt-depth or --lidar");
    }
    TerminalProgress progress;
    const OctreeSequenceSummary s =
        BuildOctreeSequence(dataset, poses, args->options,
                            ProjectLayout(project).StageDir(stage_names::kOctree), progress);
    std::printf("%s\n", s.ToJson().dump(2).c_str());
  });
}

}  // namespace semap::app
