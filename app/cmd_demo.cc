#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_options.h"
#include "commands.h"
#include "core/error.h"
#include "io/atomic_file.h"
#include "io/dataset.h"
#include "pipeline/default_pipeline.h"
#include "synth/sequence.h"
#include "terminal_progress.h"

namespace semap::app {
namespace fs = std::filesystem;

namespace {

// The synthetic world is reused when it was generated with the same options.
bool WorldIsCurrent(const fs::path& dir, const SynthOptions& options) {
  const fs::path manifest = dir / "synth.json";
  if (!fs::exists(manifest)) return false;
  const auto j = nlohmann::json::parse(ReadFileBytes(manifest), nullptr, false);
  return !j.is_discarded() && j.value("options", nlohmann::json()) == options.ToJson();
}

}  // namespace

void AddDemoCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "demo",
      "Generate the built-in synthetic street and run every stage on it, printing the "
      "figures of each stage against ground truth");
  auto options = std::make_shared<SynthOptions>();
  auto out = std::make_shared<std::string>("out/demo");
  AddSynthOptions(*cmd, *options);
  cmd->add_option("--out", *out, "project folder (the world goes to <out>/dataset)")
      ->capture_default_str();
  cmd->callback([options, out] {
    options->Check();
    const fs::path project = *out;
    const fs::path world = project / "dataset";
    TerminalProgress progress;
    double synth_seconds = 0;
    if (WorldIsCurrent(world, *options)) {
      std::printf("reusing synthetic world in %s\n", world.string().c_str());
    } else {
      const SynthSummary s = WriteSynthSequence(*options, world, progress);
      synth_seconds = s.seconds;
      std::printf("%s\n", s.BriefReport().c_str());
    }
    const Dataset dataset = Dataset::Open(world);
    PipelineConfig config;
    // Until the image-labelling stage lands, the octree labels its points with the ground truth,
    // as the labelled mesh and the ground map do; its range matches the fused surface's.
    config.octree.gt_labels = true;
    config.octree.max_depth_m = config.fusion.tsdf.max_depth_m;
    const Pipeline pipeline = MakeDefaultPipeline(config);
    const PipelineSummary summary = pipeline.Run(dataset, project, PipelineOptions{}, progress);
    std::printf("\nSemap demo: %d frames of a synthetic street, project in %s\n", dataset.size(),
                project.string().c_str());
    std::printf("  %-10s %8.1f s\n%s", "synth", synth_seconds, summary.BriefReport().c_str());
    std::printf("report: %s\n", (project / "manifest.json").string().c_str());
  });
}

}  // namespace semap::app
