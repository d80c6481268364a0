#include <cstdio>
#include <filesystem>

#include "cli_options.h"
#include "commands.h"
#include "core/error.h"
#include "io/atomic_file.h"
#include "io/dataset.h"
#include "stereo/depth_evaluation.h"
#include "stereo/depth_sequence.h"
#include "terminal_progress.h"

namespace semap::app {
namespace fs = std::filesystem;

void AddDepthCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "depth", "Disparity by SGBM and metric depth maps (PFM, metres) for a range of frames");
  struct Args {
    std::string dataset, out, frames = "0:", poses = "dataset";
    DepthSequenceOptions options;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("DATASET", args->dataset, "dataset (see 'semap info')")->required();
  cmd->add_option("--out", args->out, "output folder")->required();
  cmd->add_option("--frames", args->frames, "frame range A:B (B exclusive)")->capture_default_str();
  cmd->add_flag("--ply", args->options.write_clouds,
                "also write coloured point clouds (world frame when poses exist)");
  AddStereoOptions(*cmd, args->options.stereo);
  AddDepthConsistencyOptions(*cmd, args->options.consistency);
  cmd->add_option("--poses", args->poses,
                  std::string("poses of the multi-view test: ") + kPosesHelp)
      ->capture_default_str();
  cmd->callback([args] {
    const Dataset dataset = Dataset::Open(args->dataset);
    std::tie(args->options.first_frame, args->options.end_frame) = ParseFrameRange(args->frames);
    if (args->options.consistency.enabled()) {
      args->options.world_from_ref = CommandPoses(args->poses, dataset, args->out);
    }
    TerminalProgress progress;
    const DepthSequenceSummary s =
        ComputeDepthSequence(dataset, args->options, args->out, progress);
    std::printf("%s\n", s.ToJson().dump(2).c_str());
  });
}

void AddEvalDepthCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "eval-depth",
      "Accuracy of stereo depth: a Middlebury scene (bad-2/bad-4, mean abs disparity error), a "
      "KITTI frame against its LiDAR scan, or a dataset with ground-truth depth (by distance "
      "band)");
  struct Args {
    std::string path, frames = "0:", json, poses = "dataset";
    StereoOptions stereo;
    DepthConsistencyOptions consistency;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("PATH", args->path, "Middlebury scene folder or dataset")->required();
  cmd->add_option("--frames", args->frames,
                  "frames to score (LiDAR: the first with a scan in the range)")
      ->capture_default_str();
  cmd->add_option("--json", args->json, "also write the figures to this JSON file");
  AddStereoOptions(*cmd, args->stereo);
  AddDepthConsistencyOptions(*cmd, args->consistency);
  cmd->add_option("--poses", args->poses,
                  std::string("poses of the multi-view test (a dataset): ") + kPosesHelp)
      ->capture_default_str();
  cmd->callback([args] {
    nlohmann::json result;
    const fs::path path = args->path;
    // Only a sequence with ground truth is scored frame by frame (opened again below).
    if (args->consistency.enabled() &&
        (fs::exists(path / "disp0.pfm") || !Dataset::Open(path).has_gt_depth())) {
      throw Error(path,
                  "--multiview needs a sequence with ground-truth depth (a Middlebury scene or a "
                  "LiDAR frame is scored alone)");
    }
    if (fs::exists(path / "disp0.pfm")) {
      result = {{"middlebury", path.filename().string()},
                {"metrics", EvaluateMiddlebury(path, args->stereo).ToJson()}};
    } else {
      const Dataset dataset = Dataset::Open(path);
      auto [first, end] = ParseFrameRange(args->frames);
      if (end < 0) end = dataset.size();
      if (dataset.has_gt_depth()) {
        DepthSequenceOptions options{.stereo = args->stereo,
                                     .consistency = args->consistency,
                                     .first_frame = first,
                                     .end_frame = end};
        if (options.consistency.enabled()) {
          options.world_from_ref = CommandPoses(args->poses, dataset, fs::path());
        }
        const fs::path scratch = fs::temp_directory_path() / "semap-eval-depth";
        TerminalProgress progress;
        const DepthSequenceSummary s = ComputeDepthSequence(dataset, options, scratch, progress);
        fs::remove_all(scratch);
        result = {{"dataset", path.string()},
                  {"frames", s.frames},
                  {"metrics", s.accuracy},
                  {"sgbm_ms_per_frame", s.sgbm_ms_per_frame},
                  {"consistency_ms_per_frame", s.consistency_ms_per_frame},
                  {"consistency_dropped_pct", s.consistency_dropped_pct}};
      } else {
        int frame = first;
        while (frame < end &&
               !(dataset.frames()[frame].velodyne && dataset.frames()[frame].right)) {
          ++frame;
        }
        if (frame >= end) {
          throw Error(path,
                      "no ground-truth depth and no frame with both a right image and a "
                      "velodyne scan in the range");
        }
        result = {{"dataset", path.string()},
                  {"lidar", EvaluateAgainstLidar(dataset, frame, args->stereo).ToJson()}};
      }
    }
    result["stereo_options"] = args->stereo.ToJson();
    std::printf("%s\n", result.dump(2).c_str());
    if (!args->json.empty()) WriteTextFileAtomically(args->json, result.dump(2) + "\n");
  });
}

}  // namespace semap::app
