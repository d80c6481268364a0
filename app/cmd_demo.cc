#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_options.h"
#include "commands.h"
#include "core/error.h"
#include "demo_area.h"
#include "io/atomic_file.h"
#include "io/dataset.h"
#include "io/json_fields.h"
#include "io/project.h"
#include "pipeline/default_pipeline.h"
#include "recursive/recursive_sequence.h"
#include "segmentation/segmentation_model.h"
#include "segmentation/training_set.h"
#include "stereo/depth_sequence.h"
#include "synth/sequence.h"
#include "terminal_progress.h"
#include "ui/report_command.h"

namespace semap::app {
namespace fs = std::filesystem;

namespace {

// The models of the demo and the seconds spent training them (0 when reused).
struct DemoModels {
  fs::path segmentation, recursive;
  double seconds = 0;
};

// How the models are made, recorded beside them; models made another way (or beside an
// unreadable recipe) are not reused.
nlohmann::json Recipe(const SegmentationOptions& unary, const StereoOptions& stereo,
                      const DepthConsistencyOptions& consistency) {
  std::string train = "semap train --dataset dataset --frame-step 2 --out street.semapseg";
  if (unary.kind == UnaryKind::kNetwork) {
    char fcn[96];
    std::snprintf(fcn, sizeof(fcn), " --kind fcn --steps %d --photometric %g", unary.network.steps,
                  unary.network.photometric);
    train += fcn;
  }
  char depth[160];
  std::snprintf(
      depth, sizeof(depth),
      "semap depth dataset --out depth --min-confidence %g --multiview %d --poses dataset",
      stereo.refine.min_confidence, consistency.neighbours);
  return {{"commands",
           {train, depth, "semap train-recursive dataset --depth depth --model street.semaprec"}},
          {"stereo", json::Write(stereo)},
          {"depth_consistency", json::Write(consistency)}};
}

// The demo's models are trained on a second street (the next seed), so the labels of the demo's
// street are predictions, not a replay of its ground truth; they are reused while that street
// and the recipe are unchanged. The recursive labeller learns from the depth it will be run on,
// the depth stage's maps (SGBM and the multi-view test, here through the street's own poses),
// not from the street's ground-truth depth.
DemoModels TrainDemoModels(const SynthOptions& demo, const SegmentationOptions& unary,
                           const StereoOptions& stereo, const DepthConsistencyOptions& consistency,
                           const fs::path& dir, Progress& progress) {
  SynthOptions options = demo;
  options.seed = demo.seed + 1;
  options.frames = std::min(demo.frames, 40);
  const auto start = std::chrono::steady_clock::now();
  const fs::path world = dir / "dataset";
  const fs::path recipe_file = dir / "recipe.json";
  DemoModels models{dir / "street.semapseg", dir / "street.semaprec"};
  const bool current = SynthSequenceIsCurrent(world, options);
  const nlohmann::json recipe = Recipe(unary, stereo, consistency);
  if (current && fs::exists(models.segmentation) && fs::exists(models.recursive) &&
      fs::exists(recipe_file) &&
      nlohmann::json::parse(ReadFileBytes(recipe_file), nullptr, false) == recipe) {
    std::printf("reusing the models trained on %s\n", world.string().c_str());
    return models;
  }
  if (!current) {
    std::printf("%s\n", WriteSynthSequence(options, world, progress).BriefReport().c_str());
  }
  const Dataset dataset = Dataset::Open(world);
  const LabelSet labels = LabelSet::Load(*dataset.gt_label_set());
  DatasetTrainingOptions training;
  training.frame_step = 2;
  const TrainingSet set = TrainingSetFromDataset(dataset, labels, training);
  SegmentationModel::Train(set, labels, unary, progress).Save(models.segmentation);
  // The training folder is laid out as a project of the training street: its depth stage's maps.
  const fs::path depth_dir = ProjectLayout(dir).DepthDir();
  DepthSequenceOptions depth{.stereo = stereo, .consistency = consistency};
  if (consistency.enabled())
    depth.world_from_ref = PoseSource{"dataset"}.Resolve(nullptr, &dataset);
  ComputeDepthSequence(dataset, depth, depth_dir, progress);
  nlohmann::json report;
  TrainRecursiveModel(dataset, RecursiveDepthSource{depth_dir}, RecursiveTrainOptions{}, report,
                      progress)
      .Save(models.recursive);
  WriteTextFileAtomically(recipe_file, recipe.dump(2));
  models.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("trained the image classifier and the recursive labeller on %s (%.1f s)\n",
              world.string().c_str(), models.seconds);
  return models;
}

}  // namespace

void AddDemoCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "demo",
      "Generate the built-in synthetic street, train the image classifier and the recursive "
      "labeller on a second street (the next seed), and run every stage, printing the figures "
      "of each stage against ground truth");
  auto options = std::make_shared<SynthOptions>();
  auto out = std::make_shared<std::string>("out/demo");
  AddSynthOptions(*cmd, *options);
  cmd->add_option("--out", *out, "project folder (the world goes to <out>/dataset)")
      ->capture_default_str();
  auto no_report = std::make_shared<bool>(false);
  cmd->add_flag("--no-report", *no_report,
                "skip the report (PROJECT/report/index.html, made when an X server is there)");
  auto unary = std::make_shared<SegmentationOptions>();
  unary->network.steps = 1000;
  AddChoice(*cmd, "--unary", unary->kind, kUnaryKindNames,
            "the image classifier (`semap train --kind`)");
  cmd->add_option("--fcn-steps", unary->network.steps, "with --unary fcn: its training steps")
      ->capture_default_str();
  auto no_area = std::make_shared<bool>(false);
  cmd->add_flag("--no-area", *no_area,
                "skip the map area (<out>/area: a 40-frame street and the drive back, each run "
                "as segments, merged per drive and into one area, as `semap workflow` does)");
  cmd->callback([options, unary, out, no_report, no_area] {
    options->Check();
    const fs::path project = *out;
    const fs::path world = project / "dataset";
    TerminalProgress progress;
    double synth_seconds = 0;
    if (SynthSequenceIsCurrent(world, *options)) {
      std::printf("reusing synthetic world in %s\n", world.string().c_str());
    } else {
      const SynthSummary s = WriteSynthSequence(*options, world, progress);
      synth_seconds = s.seconds;
      std::printf("%s\n", s.BriefReport().c_str());
    }
    PipelineConfig config;
    const DemoModels models = TrainDemoModels(
        *options, *unary, config.stereo, config.depth_consistency, project / "training", progress);
    const Dataset dataset = Dataset::Open(world);
    // The labels stage labels every frame; the octree, mesh and map take its labels. The octree's
    // range matches the fused surface's.
    config.label_model = models.segmentation.string();
    config.recursive_model = models.recursive.string();
    config.octree.max_depth_m = config.fusion.tsdf.max_depth_m;
    const Pipeline pipeline = MakeDefaultPipeline(config);
    const PipelineSummary summary = pipeline.Run(dataset, project, PipelineOptions{}, progress);
    std::printf("\nSemap demo: %d frames of a synthetic street, project in %s\n", dataset.size(),
                project.string().c_str());
    std::printf("  %-10s %8.1f s\n  %-10s %8.1f s\n%s", "synth", synth_seconds, "training",
                models.seconds, summary.BriefReport().c_str());
    std::printf("figures: %s\n", ProjectLayout(project).Manifest().string().c_str());
    if (!*no_area) RunDemoArea(*options, config, project / "area", progress);
    const char* display = std::getenv("DISPLAY");
    if (*no_report) return;
    if (display == nullptr || *display == '\0') {
      std::printf("report: run `xvfb-run -a semap report %s` for its page of charts\n",
                  project.string().c_str());
      return;
    }
    ui::RunReport({.project = project, .out = ProjectLayout(project).ReportDir()}, progress);
  });
}

}  // namespace semap::app
