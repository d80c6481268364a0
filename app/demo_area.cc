#include "demo_area.h"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/dataset.h"
#include "io/project.h"
#include "pipeline/default_pipeline.h"
#include "pipeline/workflow.h"

namespace semap::app {
namespace fs = std::filesystem;

namespace {

// Frames of each drive (at most the demo's): two segments with context each, and a street long
// enough that both drives see a stretch of it (each camera sees the ground from about 6 m ahead,
// so a drive of 12 frames and its drive back see none of the same ground).
constexpr int kDriveFrames = 40;

// The synthetic street `options` in `dir`, written unless it is there already.
Dataset SyntheticDrive(const SynthOptions& options, const fs::path& dir, Progress& progress) {
  if (!SynthSequenceIsCurrent(dir, options)) WriteSynthSequence(options, dir, progress);
  return Dataset::Open(dir);
}

// What a drive's or the area's project shows, with the time its runs took (when they ran).
struct AreaPart {
  std::string name;
  PipelineSummary summary;  ///< of its project
  double seconds = 0;
  bool reused = true;  ///< every stage of every run was cached
  void Add(const PipelineSummary& run) {
    for (const StageOutcome& s : run.stages) {
      seconds += s.seconds;
      reused = reused && s.reused;
    }
  }
};

nlohmann::json Figure(const PipelineSummary& summary, const char* stage, const char* key) {
  for (const StageOutcome& s : summary.stages) {
    if (s.name == stage && s.summary.contains(key)) return s.summary[key];
  }
  return nullptr;
}

std::string Text(const nlohmann::json& figure) { return figure.is_null() ? "-" : figure.dump(); }

void PrintPart(const AreaPart& part) {
  std::printf(
      "  %-8s %6.1f s%s  ground map %s cells (from above %s %%), mesh %s faces (accuracy %s %%, "
      "completeness %s %%)\n",
      part.name.c_str(), part.seconds, part.reused ? " (cached)" : "",
      Text(Figure(part.summary, stage_names::kGroundmap, "observed_cells")).c_str(),
      Text(Figure(part.summary, stage_names::kGroundmap, "top_down_pct")).c_str(),
      Text(Figure(part.summary, stage_names::kFusion, "faces")).c_str(),
      Text(Figure(part.summary, stage_names::kFusion, "accuracy_pct")).c_str(),
      Text(Figure(part.summary, stage_names::kFusion, "completeness_pct")).c_str());
}

}  // namespace

void RunDemoArea(const SynthOptions& street, PipelineConfig config, const fs::path& dir,
                 Progress& progress) {
  SynthOptions forward = street;
  forward.frames = std::min(street.frames, kDriveFrames);
  forward.moving_vehicles = false;  // a drive back meets parked cars only (SynthOptions::reverse)
  SynthOptions back = forward;
  back.reverse = true;
  const std::vector<std::pair<std::string, SynthOptions>> streets = {{"forward", forward},
                                                                     {"back", back}};
  // The drives' poses share the world frame, as a fleet's GNSS poses do: the stages run on them.
  config.given_poses = true;
  const Pipeline pipeline = MakeDefaultPipeline(config);
  // The multi-view depth test's neighbours: the segments' depth maps are then those of one run.
  const int context = config.depth_consistency.neighbours;
  const int segment_frames = (forward.frames + 1) / 2;  // two segments
  const std::vector<std::pair<int, int>> segments =
      SplitIntoSegments(forward.frames, segment_frames);
  // The stages of the workflow's jobs: the labelled mesh and the export run in the merges only.
  const WorkflowStages stages =
      JobStages(!config.label_model.empty(), !config.recursive_model.empty());

  std::vector<AreaPart> parts;
  std::vector<fs::path> datasets, projects;
  for (const auto& [name, options] : streets) {
    AreaPart part{name};
    const Dataset drive = SyntheticDrive(options, dir / "streets" / name, progress);
    PipelineOptions merge{.only = stages.merge};
    for (const auto& [first, end] : segments) {
      const fs::path segment =
          dir / name / "segments" / (std::to_string(first) + "-" + std::to_string(end));
      part.Add(pipeline.Run(drive.Segment(std::max(0, first - context),
                                          std::min(drive.size(), end + context), first, end),
                            segment, PipelineOptions{.only = stages.segment}, progress));
      merge.merge_from.push_back(segment);
    }
    projects.push_back(dir / name / "project");
    part.summary = pipeline.Run(drive, projects.back(), merge, progress);
    part.Add(part.summary);
    parts.push_back(std::move(part));
    datasets.push_back(drive.root());
  }
  const Dataset area = Dataset::WriteArea(dir / "area.json", datasets);
  const PipelineOptions merge{.only = stages.merge, .merge_from = projects};
  AreaPart whole{"area", pipeline.Run(area, dir / "project", merge, progress)};
  whole.Add(whole.summary);
  parts.push_back(std::move(whole));

  // The same work as jobs, for drives too long for one machine (docs/scale.md).
  WorkflowOptions workflow;
  workflow.segment_frames = segment_frames;
  workflow.context = context;
  std::error_code ec;
  workflow.semap = fs::read_symlink("/proc/self/exe", ec).string();
  workflow.label_model = config.label_model;
  workflow.recursive_model = config.recursive_model;
  char octree[64];  // the demo's octree range (its one option off the defaults but the models)
  std::snprintf(octree, sizeof(octree), "--octree-max-depth %g", config.octree.max_depth_m);
  workflow.run_options = octree;
  workflow.areas = {{"street", {"forward", "back"}}};
  WriteWorkflow(datasets, workflow, dir / "workflow");

  std::printf(
      "\nMap area: a %d-frame street and the drive back along it, on their given poses; "
      "each drive ran as segments",
      forward.frames);
  for (const auto& [first, end] : segments) std::printf(" %d:%d", first, end);
  std::printf(" (context %d) merged into its project, then both drives into the area\n", context);
  for (const AreaPart& part : parts) PrintPart(part);
  const auto number = [&](size_t part, const char* stage, const char* key) {
    const nlohmann::json figure = Figure(parts[part].summary, stage, key);
    return figure.is_number() ? figure.get<double>() : 0.0;
  };
  const double cells = number(0, stage_names::kGroundmap, "observed_cells");
  const double faces =
      number(0, stage_names::kFusion, "faces") + number(1, stage_names::kFusion, "faces");
  if (cells > 0 && faces > 0) {
    std::printf(
        "  the area maps %.0f %% more ground cells than the forward drive alone; its mesh has "
        "%.1f %% fewer faces than the two drives' meshes (the street both saw is fused once)\n",
        100 * (number(2, stage_names::kGroundmap, "observed_cells") / cells - 1),
        100 * (1 - number(2, stage_names::kFusion, "faces") / faces));
  }
  std::printf(
      "area: %s (semap view %s)\nas Snakemake jobs: cd %s && snakemake --profile "
      "profiles/local (scripts/setup.sh --cluster installs Snakemake)\n",
      (dir / "area.json").string().c_str(), (dir / "project").string().c_str(),
      (dir / "workflow").string().c_str());
}

}  // namespace semap::app
