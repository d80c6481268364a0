#include <cstdio>

#include "cli_options.h"
#include "commands.h"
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
    PipelineOptions options;
    PipelineConfig config;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("DATASET", args->dataset, "dataset to process (see 'semap info')")->required();
  cmd->add_option("--out", args->out, "project folder to write")->required();
  cmd->add_option("--only", args->options.only,
                  "run only these stages and the ones they need (not the stages after them)")
      ->delimiter(',');
  cmd->add_flag("--force", args->options.force, "re-run stages even when their output is cached");
  cmd->add_flag("--given-poses", args->config.given_poses,
                "later stages use the dataset's poses instead of the odometry's");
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
  cmd->callback([args] {
    const Dataset dataset = Dataset::Open(args->dataset);
    TerminalProgress progress;
    const Pipeline pipeline = MakeDefaultPipeline(args->config);
    const PipelineSummary summary = pipeline.Run(dataset, args->out, args->options, progress);
    std::printf("project %s (%.1f s)\n%s", args->out.c_str(), summary.seconds,
                summary.BriefReport().c_str());
  });
}

}  // namespace semap::app
