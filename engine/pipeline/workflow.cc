#include "pipeline/workflow.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "core/error.h"
#include "core/resources.h"
#include "io/atomic_file.h"
#include "io/project.h"

namespace semap {
namespace fs = std::filesystem;

namespace {

// A YAML scalar: JSON's quoted string is valid YAML.
std::string Quoted(const std::string& text) { return nlohmann::json(text).dump(); }

// A word for the shell: single-quoted, its single quotes escaped.
std::string ShellWord(const std::string& text) {
  std::string word = "'";
  for (char c : text) word += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return word + "'";
}

// Wall-clock minutes for a job of `frames` frames at `s_per_frame`: three times the measured
// cost (a busier node, slower disks) plus ten minutes of start-up.
int RuntimeMinutes(int frames, double s_per_frame) {
  return static_cast<int>(std::ceil(3 * frames * s_per_frame / 60)) + 10;
}

// The drives' names in config.yaml: their folders' names, made unique.
std::vector<std::string> DriveNames(const std::vector<Dataset>& datasets) {
  std::vector<std::string> names;
  std::map<std::string, int> seen = {{"areas", 1}};  // the areas' folder
  for (const Dataset& d : datasets) {
    fs::path root = fs::absolute(d.root()).lexically_normal();
    if (root.filename().empty()) root = root.parent_path();
    std::string name;
    for (char c : root.filename().string()) {
      name += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' ? c : '_';
    }
    if (name.empty()) name = "drive";
    const int n = seen[name]++;
    names.push_back(n == 0 ? name : name + "_" + std::to_string(n + 1));
  }
  return names;
}

// An area's drive, named by its config name or its dataset's path: its index.
size_t FindDrive(const std::string& area, const std::string& drive,
                 const std::vector<std::string>& names, const std::vector<Dataset>& datasets) {
  for (size_t d = 0; d < names.size(); ++d) {
    if (names[d] == drive) return d;
  }
  std::error_code ec;
  for (size_t d = 0; d < datasets.size(); ++d) {
    if (fs::equivalent(datasets[d].root(), drive, ec)) return d;
  }
  throw Error("workflow: area '" + area + "': '" + drive + "' is none of the drives");
}

// The drives of each area, as indices; checked: names are words, two or more distinct drives.
std::vector<std::vector<size_t>> AreaDrives(const WorkflowOptions& options,
                                            const std::vector<std::string>& names,
                                            const std::vector<Dataset>& datasets) {
  std::vector<std::vector<size_t>> areas;
  std::set<std::string> seen;
  for (const auto& [area, drives] : options.areas) {
    const bool word = !area.empty() && std::all_of(area.begin(), area.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
    });
    if (!word) throw Error("workflow: area name '" + area + "' must be letters, digits, - or _");
    if (!seen.insert(area).second) throw Error("workflow: area '" + area + "' is given twice");
    std::vector<size_t> members;  // in the order given
    for (const std::string& drive : drives) {
      const size_t d = FindDrive(area, drive, names, datasets);
      if (std::find(members.begin(), members.end(), d) != members.end()) {
        throw Error("workflow: area '" + area + "' lists drive '" + drive + "' twice");
      }
      members.push_back(d);
    }
    if (members.size() < 2) throw Error("workflow: area '" + area + "' needs two drives or more");
    areas.push_back(std::move(members));
  }
  return areas;
}

std::string Readme(const std::vector<std::string>& drives, const std::string& semap) {
  std::string text =
      "# Semap workflow\n\n"
      "Written by `semap workflow` for " +
      std::to_string(drives.size()) +
      " drive(s). `config.yaml` lists the drives, their segments, the options of every "
      "`semap run` and each rule's threads, memory and run time; edit it and run again.\n\n"
      "Run it on this machine (as many jobs at once as it has cores):\n\n"
      "    snakemake --profile profiles/local\n\n"
      "or one job per node slot on a Slurm cluster (set `slurm_partition` in "
      "`profiles/slurm/config.yaml` first):\n\n"
      "    snakemake --profile profiles/slurm\n\n"
      "`snakemake -n` shows what would run. Per drive the results are:\n\n"
      "- `<drive>/odometry/`: the drive's poses (`odometry/poses.txt`), computed once;\n"
      "- `<drive>/segments/<segment>/`: each segment's project (`semap run --frames`);\n"
      "- `<drive>/project/`: the drive's project, merged from its segments "
      "(`semap run --merge`): open it with `" +
      semap +
      " view <drive>/project`;\n"
      "- `areas/<area>/project/`: a map area's project, merged from its drives' projects "
      "(`semap run areas/<area>.json --merge`); its drives run on their datasets' poses, "
      "which share the area's world frame.\n\n"
      "A job that fails or is killed runs again alone the next time; finished segments "
      "are kept (`<drive>/segments/<segment>.done`). Logs: `<drive>/logs/`; each job's wall "
      "time and peak memory: `<drive>/benchmarks/`. "
      "Installing Snakemake and Slurm's tools: `scripts/setup.sh --cluster`. "
      "See docs/scale.md in Semap's repository.\n";
  return text;
}

}  // namespace

void WorkflowOptions::Check() const {
  if (segment_frames < 1) throw Error("workflow: --segment-frames must be at least 1");
  if (context < 0) throw Error("workflow: --overlap must not be negative");
  if (semap.empty() || !fs::path(semap).is_absolute()) {
    throw Error("workflow: the semap executable must be an absolute path");
  }
  for (const std::string* model : {&label_model, &recursive_model}) {
    if (!model->empty() && !fs::is_regular_file(*model)) throw Error(*model, "no such model file");
  }
}

std::vector<std::pair<int, int>> SplitIntoSegments(int frames, int segment_frames) {
  SEMAP_CHECK(frames > 0 && segment_frames > 0) << frames << " frames, " << segment_frames;
  std::vector<std::pair<int, int>> segments;
  for (int first = 0; first < frames; first += segment_frames) {
    segments.emplace_back(first, std::min(frames, first + segment_frames));
  }
  // A short rest (under half a segment) joins the segment before it.
  if (segments.size() > 1 &&
      2 * (segments.back().second - segments.back().first) < segment_frames) {
    const int end = segments.back().second;
    segments.pop_back();
    segments.back().second = end;
  }
  return segments;
}

WorkflowStages JobStages(bool label_model, bool recursive_model) {
  WorkflowStages stages{
      {stage_names::kDepth, stage_names::kFusion, stage_names::kOctree, stage_names::kGroundmap},
      {stage_names::kCheck, stage_names::kDepth, stage_names::kFusion, stage_names::kOctree,
       stage_names::kSemantic3d, stage_names::kGroundmap, stage_names::kExport}};
  for (const auto& [model, stage] :
       {std::pair{label_model, stage_names::kLabels}, {recursive_model, stage_names::kRecursive}}) {
    if (!model) continue;
    stages.segment.emplace_back(stage);
    stages.merge.emplace_back(stage);
  }
  return stages;
}

std::vector<std::string> WriteWorkflow(const std::vector<fs::path>& dataset_paths,
                                       const WorkflowOptions& options, const fs::path& dir,
                                       const JobCosts& costs) {
  options.Check();
  if (dataset_paths.empty()) throw Error("workflow: no datasets");
  std::vector<Dataset> datasets;
  datasets.reserve(dataset_paths.size());
  for (const fs::path& path : dataset_paths) datasets.push_back(Dataset::Open(path));
  const std::vector<std::string> names = DriveNames(datasets);

  const WorkflowStages stages =
      JobStages(!options.label_model.empty(), !options.recursive_model.empty());
  const auto joined = [](const std::vector<std::string>& stage_list) {
    std::string text;
    for (const std::string& name : stage_list) text += (text.empty() ? "" : ",") + name;
    return text;
  };
  double segment_s = costs.segment_s_per_frame;
  std::string run_options = options.run_options;
  nlohmann::json models = nlohmann::json::array();  // the jobs' inputs: retraining re-runs them
  const auto add_model = [&](const std::string& model, const char* flag, double s_per_frame) {
    if (model.empty()) return;
    segment_s += s_per_frame;
    const std::string path = fs::absolute(model).string();
    run_options += std::string(" ") + flag + " " + ShellWord(path);
    models.push_back(path);
  };
  add_model(options.label_model, "--label-model", costs.labels_s_per_frame);
  add_model(options.recursive_model, "--recursive-model", costs.recursive_s_per_frame);

  // Each area's dataset (io/area.cc), opened here so that drives that do not fit together
  // (another camera, no poses) are refused before any job runs.
  const std::vector<std::vector<size_t>> area_drives = AreaDrives(options, names, datasets);
  std::vector<bool> given_poses(datasets.size(), false);
  std::string areas;
  int largest_area = 0;
  std::vector<std::string> written;
  for (size_t a = 0; a < area_drives.size(); ++a) {
    const std::string& name = options.areas[a].first;
    std::vector<fs::path> roots;
    std::string members;
    for (const size_t d : area_drives[a]) {
      given_poses[d] = true;
      roots.push_back(datasets[d].root());
      members += std::string(members.empty() ? "" : ", ") + Quoted(names[d]);
    }
    const std::string relative = "areas/" + name + ".json";
    EnsureWritableDir(dir / "areas");
    const Dataset area = Dataset::WriteArea(dir / relative, roots);
    written.push_back(relative);
    largest_area = std::max(largest_area, area.size());
    areas += "  " + Quoted(name) + ":\n";
    areas += "    dataset: " + Quoted(fs::absolute(dir / relative).string()) + "\n";
    areas += "    frames: " + std::to_string(area.size()) + "\n";
    areas += "    drives: [" + members + "]\n";
  }

  int longest_drive = 0, longest_segment = 0;
  std::string drives;
  for (size_t d = 0; d < datasets.size(); ++d) {
    const int frames = datasets[d].size();
    longest_drive = std::max(longest_drive, frames);
    drives += "  " + Quoted(names[d]) + ":\n";  // quoted: "00" is a name, not a number
    drives += "    dataset: " + Quoted(fs::absolute(datasets[d].root()).string()) + "\n";
    drives += "    frames: " + std::to_string(frames) + "\n";
    if (given_poses[d]) drives += "    given_poses: true  # in an area: its dataset's poses\n";
    drives += "    segments:\n";
    int k = 0;
    for (const auto& [first, end] : SplitIntoSegments(frames, options.segment_frames)) {
      char id[16];
      std::snprintf(id, sizeof(id), "s%03d", k++);
      drives += "      " + std::string(id) + ": [" + std::to_string(first) + ", " +
                std::to_string(end) + "]\n";
      longest_segment = std::max(longest_segment, end - first + 2 * options.context);
    }
  }
  const auto memory = [](double mb) { return static_cast<int>(std::ceil(mb * 4 / 3 / 100) * 100); };
  const auto rule = [](const char* name, int threads, int mem_mb, int minutes) {
    return std::string("  ") + name + ": {threads: " + std::to_string(threads) +
           ", mem_mb: " + std::to_string(mem_mb) + ", runtime: " + std::to_string(minutes) + "}\n";
  };
  std::string config =
      "# Semap's workflow (docs/scale.md), written by `semap workflow`. Edit and run snakemake "
      "again.\n"
      "semap: " +
      Quoted(options.semap) +
      "\n"
      "# Options of every `semap run`.\n"
      "run_options: " +
      Quoted(run_options) +
      "\n"
      "# The model files those options name: inputs of the segment and merge jobs.\n"
      "models: " +
      models.dump() +
      "\n"
      "# Frames a segment reads on either side of its own (the multi-view depth test, the\n"
      "# recursive labeller's history).\n"
      "context: " +
      std::to_string(options.context) +
      "\n"
      "segment_stages: " +
      Quoted(joined(stages.segment)) +
      "\n"
      "merge_stages: " +
      Quoted(joined(stages.merge)) +
      "\n"
      "# Per rule: threads, memory (MB) and wall time (minutes), from the costs measured in\n"
      "# docs/scale.md (a third more memory; three times the time, plus ten minutes).\n"
      "resources:\n" +
      rule("odometry", 1, memory(costs.odometry_mem_mb),
           RuntimeMinutes(longest_drive, costs.odometry_s_per_frame)) +
      rule("segment", 1,
           memory(costs.segment_mem_mb + costs.segment_mem_mb_per_frame * longest_segment),
           RuntimeMinutes(longest_segment, segment_s)) +
      rule("merge", 2, memory(costs.merge_mem_mb + costs.merge_mem_mb_per_frame * longest_drive),
           RuntimeMinutes(longest_drive, costs.merge_s_per_frame)) +
      // An area's merge holds its whole octree and re-runs the labelled mesh and export over
      // all its frames: a drive's merge, as large as the area.
      rule("area", 2, memory(costs.merge_mem_mb + costs.merge_mem_mb_per_frame * largest_area),
           RuntimeMinutes(largest_area, costs.merge_s_per_frame)) +
      "drives:\n" + drives +
      "# Map areas: drives in one world frame, merged after their own merges.\n"
      "areas:" +
      (areas.empty() ? std::string(" {}\n") : "\n" + areas);

  EnsureWritableDir(dir);
  const fs::path resources = ResourceDir() / "workflow";
  for (const char* file :
       {"Snakefile", "profiles/local/config.yaml", "profiles/slurm/config.yaml"}) {
    WriteTextFileAtomically(dir / file, ReadFileBytes(resources / file));
    written.push_back(file);
  }
  WriteTextFileAtomically(dir / "config.yaml", config);
  written.push_back("config.yaml");
  WriteTextFileAtomically(dir / "README.md", Readme(names, options.semap));
  written.push_back("README.md");
  return written;
}

}  // namespace semap
