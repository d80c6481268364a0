#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "core/error.h"
#include "pipeline/workflow.h"

namespace semap::app {

void AddWorkflowCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "workflow",
      "Write a Snakemake workflow over drives into DIR (docs/scale.md): the odometry once per "
      "drive, `semap run --frames A:B` per segment, one merge per drive (`semap run "
      "--merge`) and one per map area (--area), run locally (snakemake --profile profiles/local) "
      "or on a Slurm cluster "
      "(--profile profiles/slurm)");
  struct Args {
    std::vector<std::string> datasets;
    std::string out;
    WorkflowOptions options;
    std::vector<std::string> areas;
  };
  auto args = std::make_shared<Args>();
  std::error_code ec;
  args->options.semap = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  cmd->add_option("DATASET", args->datasets, "the drives (see 'semap info')")->required();
  cmd->add_option("--out", args->out, "workflow folder to write")->required();
  cmd->add_option("--segment-frames", args->options.segment_frames,
                  "frames of each segment's own, about (a shorter rest joins the last one)")
      ->capture_default_str();
  cmd->add_option("--overlap", args->options.context,
                  "frames each segment reads on either side of its own (semap run --context)")
      ->capture_default_str();
  cmd->add_option("--label-model", args->options.label_model,
                  "model of `semap train` for the labels stage (semap run --label-model)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--recursive-model", args->options.recursive_model,
                  "model of `semap train-recursive` (semap run --recursive-model)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--area", args->areas,
                  "a map area, NAME=DRIVE,DRIVE,...: drives (names or dataset paths) whose "
                  "datasets' poses share one world frame; they run on those poses, and their "
                  "projects merge into areas/NAME/project (repeat for more areas)");
  cmd->add_option("--run-options", args->options.run_options,
                  "further options for every `semap run`, e.g. \"--label-crf potts\"");
  cmd->add_option("--semap", args->options.semap,
                  "the semap executable the jobs run (default: this one)")
      ->capture_default_str();
  cmd->callback([args] {
    std::vector<std::filesystem::path> datasets(args->datasets.begin(), args->datasets.end());
    args->options.semap = std::filesystem::absolute(args->options.semap).string();
    for (const std::string& area : args->areas) {
      const size_t eq = area.find('=');
      if (eq == std::string::npos)
        throw Error("--area " + area + ": expected NAME=DRIVE,DRIVE,...");
      std::vector<std::string> drives;
      for (size_t start = eq + 1; start <= area.size();) {
        const size_t comma = std::min(area.find(',', start), area.size());
        if (comma > start) drives.push_back(area.substr(start, comma - start));
        start = comma + 1;
      }
      args->options.areas.emplace_back(area.substr(0, eq), drives);
    }
    const std::vector<std::string> files = WriteWorkflow(datasets, args->options, args->out);
    std::printf("workflow %s: %zu files (%s/README.md says how to run it)\n", args->out.c_str(),
                files.size(), args->out.c_str());
  });
}

}  // namespace semap::app
