#include <cstdio>

#include "cli_options.h"
#include "commands.h"
#include "eval/odometry_metrics.h"
#include "io/atomic_file.h"
#include "io/dataset.h"
#include "io/kitti.h"
#include "odometry/odometry_sequence.h"
#include "terminal_progress.h"

namespace semap::app {

void AddOdometryCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "odometry", "Stereo visual odometry: poses of the reference camera in KITTI format");
  struct Args {
    std::string dataset, out, frames = "0:", json;
    OdometrySequenceOptions options;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("DATASET", args->dataset, "dataset with stereo pairs")->required();
  cmd->add_option("--out", args->out, "poses file to write (KITTI format)")->required();
  cmd->add_option("--frames", args->frames, "frame range A:B")->capture_default_str();
  cmd->add_option("--json", args->json, "write the summary (failures, timing, accuracy) here");
  AddOdometryOptions(*cmd, args->options.odometry);
  cmd->callback([args] {
    const Dataset dataset = Dataset::Open(args->dataset);
    std::tie(args->options.first_frame, args->options.end_frame) = ParseFrameRange(args->frames);
    TerminalProgress progress;
    const OdometrySequenceSummary s = RunOdometry(dataset, args->options, progress);
    WriteKittiPoses(args->out, s.world_from_cam);
    std::printf("%s\n", s.ToJson().dump(2).c_str());
    if (!args->json.empty()) WriteTextFileAtomically(args->json, s.ToJson().dump(2) + "\n");
  });
}

void AddEvalOdometryCommand(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("eval-odometry",
                         "KITTI odometry metrics (translation %, rotation deg/m over 100..800 m) "
                         "and absolute trajectory error of an estimate against ground truth");
  auto gt = std::make_shared<std::string>();
  auto est = std::make_shared<std::string>();
  cmd->add_option("--gt", *gt, "ground-truth poses (KITTI format)")->required();
  cmd->add_option("--est", *est, "estimated poses (KITTI format)")->required();
  cmd->callback([gt, est] {
    const OdometryMetrics m = EvaluateOdometry(ReadKittiPoses(*gt), ReadKittiPoses(*est));
    std::printf(
        "translation error  %.3f %%\nrotation error     %.5f deg/m\n"
        "ATE RMSE           %.3f m\npath length        %.1f m (%d segments)\n",
        m.translation_error_pct, m.rotation_error_deg_per_m, m.ate_rmse_m, m.path_length_m,
        m.segments);
  });
}

}  // namespace semap::app
