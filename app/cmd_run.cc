#include <algorithm>
#include <cstdio>

#include "cli_options.h"
#include "commands.h"
#include "core/error.h"
#include "core/logging.h"
#include "io/dataset.h"
#include "pipeline/default_pipeline.h"
#include "terminal_progress.h"

namespace semap::app {

void AddRunCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "run",
      "Run the pipeline on a dataset into a project folder; resumes and re-runs only the "
      "stages whose inputs or options changed");
  struct Args {
    std::string dataset;
    std::string out;
    std::string frames;
    int context = 0;
    std::string poses;
    std::vector<std::string> merge;
    PipelineOptions options;
    PipelineConfig config;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("DATASET", args->dataset,
                  "dataset to process (see 'semap info'), or an area file of several drives in "
                  "one world frame (docs/scale.md, \"Map areas\"; implies --given-poses)")
      ->required();
  cmd->add_option("--out", args->out, "project folder to write")->required();
  cmd->add_option("--only", args->options.only,
                  "run only these stages and the ones they need (not the stages after them)")
      ->delimiter(',');
  cmd->add_flag("--force", args->options.force, "re-run stages even when their output is cached");
  cmd->add_flag("--given-poses", args->config.given_poses,
                "later stages use the dataset's poses instead of the odometry's");
  cmd->add_option("--poses", args->poses,
                  "KITTI poses of all the dataset's frames (e.g. a drive's odometry/poses.txt) "
                  "in place of the dataset's own; implies --given-poses")
      ->check(CLI::ExistingFile);
  cmd->add_option("--frames", args->frames,
                  "run on a segment of the drive, frames A:B (docs/scale.md); the project's "
                  "frame numbers start at the segment's first frame, context included");
  cmd->add_option("--context", args->context,
                  "with --frames: this many frames on either side that the per-frame stages "
                  "read (multi-view depth, the recursive labeller's history) but that belong "
                  "to the neighbouring segments")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--merge", args->merge,
                  "segment projects of this dataset (run with --frames), or of an area's drives, "
                  "whose own frames cover it: the check, depth, labels, fusion, octree, ground "
                  "map and recursive stages merge their outputs, the other stages run on the "
                  "merged ones")
      ->delimiter(',')
      ->check(CLI::ExistingDirectory);
  AddStereoOptions(*cmd, args->config.stereo);
  AddDepthConsistencyOptions(*cmd, args->config.depth_consistency);
  cmd->add_flag("--gt-depth", args->config.gt_depth,
                "the fusion stage fuses the dataset's ground-truth depth");
  cmd->add_option("--label-model", args->config.label_model,
                  "model of `semap train`: adds the image labelling stage, whose labels the "
                  "octree, mesh and map stages then use")
      ->check(CLI::ExistingFile);
  AddLabellingOptions(*cmd, args->config.labelling, "label-");
  AddOdometryOptions(*cmd, args->config.odometry);
  AddFusionOptions(*cmd, args->config.fusion);
  AddOctreeOptions(*cmd, args->config.octree);
  AddSemantic3dOptions(*cmd, args->config.semantic3d, args->config.mesh_labels, "mesh-label-");
  AddGroundmapOptions(*cmd, args->config.groundmap, args->config.groundmap_labels, "groundmap-");
  cmd->add_option("--recursive-model", args->config.recursive_model,
                  "model of `semap train-recursive`: adds the recursive labeller stage")
      ->check(CLI::ExistingFile);
  AddRecursiveOptions(*cmd, args->config.recursive, "recursive-");
  cmd->callback([cmd, args] {
    if (!args->config.label_model.empty()) {
      const SegmentationModel model = SegmentationModel::Load(args->config.label_model);
      UseModelCrf(*cmd, "label-", model, args->config.labelling);
    }
    Dataset dataset = Dataset::Open(args->dataset);
    if (dataset.is_area()) args->config.given_poses = true;  // its drives' shared world frame
    if (!args->poses.empty()) {
      dataset.UsePoses(args->poses);
      args->config.given_poses = true;
    }
    if (!args->frames.empty()) {
      if (!args->merge.empty()) throw Error("--frames and --merge: a merge builds the whole drive");
      auto [first, end] = ParseFrameRange(args->frames);
      if (end < 0) end = dataset.size();
      dataset = dataset.Segment(std::max(0, first - args->context),
                                std::min(dataset.size(), end + args->context), first, end);
      const int neighbours = args->config.depth_consistency.neighbours;
      if (args->context < neighbours) {
        LogWarning("--context " + std::to_string(args->context) + " is less than the " +
                   std::to_string(neighbours) +
                   " neighbours on either side of the multi-view depth test (--multiview): the "
                   "depth maps at the segment's ends will differ from those of one run");
      }
    } else if (args->context > 0) {
      throw Error("--context needs --frames");
    }
    args->options.merge_from.assign(args->merge.begin(), args->merge.end());
    TerminalProgress progress;
    const Pipeline pipeline = MakeDefaultPipeline(args->config);
    const PipelineSummary summary = pipeline.Run(dataset, args->out, args->options, progress);
    std::printf("project %s (%.1f s)\n%s", args->out.c_str(), summary.seconds,
                summary.BriefReport().c_str());
  });
}

}  // namespace semap::app
