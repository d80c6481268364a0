#include "pipeline/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>

#include "core/error.h"
#include "core/logging.h"

namespace semap {
namespace fs = std::filesystem;

namespace {

// FNV-1a, 64 bit: stable across runs and platforms (std::hash is not).
uint64_t Fnv1a(const std::string& text, uint64_t hash = 1469598103934665603ull) {
  for (unsigned char c : text) {
    hash ^= c;
    hash *= 1099511628211ull;
  }
  return hash;
}

std::string Hex(uint64_t value) {
  char buffer[17];
  std::snprintf(buffer, sizeof(buffer), "%016llx", static_cast<unsigned long long>(value));
  return buffer;
}

std::string FileStamp(const fs::path& path) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  const auto time = fs::last_write_time(path, ec).time_since_epoch().count();
  return path.string() + ":" + std::to_string(size) + ":" + std::to_string(time);
}

}  // namespace

nlohmann::json FileFingerprint(const fs::path& path) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  const auto time = fs::last_write_time(path, ec).time_since_epoch().count();
  return {{"path", path.string()}, {"bytes", ec ? 0 : size}, {"time", ec ? 0 : time}};
}

std::string DatasetFingerprint(const Dataset& dataset) {
  std::string text = fs::absolute(dataset.root()).string() + "|" + std::to_string(dataset.size());
  for (const FramePaths& f : dataset.frames()) text += "|" + f.left.filename().string();
  text += "|" + FileStamp(dataset.frames().front().left) + "|" +
          FileStamp(dataset.frames().back().left);
  if (dataset.poses_path()) text += "|" + FileStamp(*dataset.poses_path());
  return Hex(Fnv1a(text));
}

nlohmann::json DescribeDataset(const Dataset& dataset) {
  const StereoRig& rig = dataset.rig();
  return {{"path", fs::absolute(dataset.root()).string()},
          {"kind", dataset.kind()},
          {"frames", dataset.size()},
          {"width", rig.left.width},
          {"height", rig.left.height},
          {"color", dataset.is_color()},
          {"fx", rig.left.fx},
          {"fy", rig.left.fy},
          {"cx", rig.left.cx},
          {"cy", rig.left.cy},
          {"baseline_m", rig.baseline_m},
          {"right_images", dataset.num_right_images()},
          {"poses", dataset.has_poses()},
          {"gt_labels", dataset.has_gt_labels()},
          {"gt_depth", dataset.has_gt_depth()},
          {"fingerprint", DatasetFingerprint(dataset)}};
}

void Pipeline::Add(std::unique_ptr<Stage> stage) {
  SEMAP_CHECK(stage != nullptr);
  stages_.push_back(std::move(stage));
}

PipelineSummary Pipeline::Run(const Dataset& dataset, const fs::path& project_dir,
                              const PipelineOptions& options, Progress& progress) const {
  for (const std::string& name : options.only) {
    const bool known = std::any_of(stages_.begin(), stages_.end(),
                                   [&](const auto& s) { return s->name() == name; });
    if (!known) throw Error("unknown stage '" + name + "'");
  }
  const auto start = std::chrono::steady_clock::now();
  Project project = Project::OpenOrCreate(project_dir);
  project.SetDataset(DescribeDataset(dataset));
  const std::string fingerprint = DatasetFingerprint(dataset);
  std::map<std::string, std::string> keys;
  PipelineSummary summary;
  for (const auto& stage : stages_) {
    std::string key_text = fingerprint + "|" + stage->name() + "|" + stage->options().dump();
    if (const nlohmann::json stamp = stage->fingerprint(); !stamp.is_null()) {
      key_text += "|" + stamp.dump();
    }
    for (const std::string& input : stage->inputs()) {
      SEMAP_CHECK(keys.count(input)) << stage->name() << " needs " << input << " to run first";
      key_text += "|" + keys[input];
    }
    for (const std::string& input : stage->optional_inputs()) {
      if (keys.count(input)) key_text += "|" + input + ":" + keys[input];
    }
    const std::string key = Hex(Fnv1a(key_text));
    keys[stage->name()] = key;
    const bool selected =
        options.only.empty() ||
        std::find(options.only.begin(), options.only.end(), stage->name()) != options.only.end();
    const StageRecord* cached = project.FindStage(stage->name());
    const bool valid = cached != nullptr && cached->key == key;
    if (valid && !(options.force && selected)) {
      summary.stages.push_back({stage->name(), true, cached->seconds, cached->summary});
      continue;
    }
    if (!selected) {
      throw Error("stage '" + stage->name() +
                  "' has no valid output for this dataset and options;"
                  " run it too (or drop --only)");
    }
    LogInfo("stage " + stage->name() + ": " + stage->description());
    project.ForgetStage(stage->name());
    project.Save();
    const auto stage_start = std::chrono::steady_clock::now();
    StageContext context{dataset, project, progress};
    StageRecord record = stage->Run(context);
    record.key = key;
    record.options = stage->options();
    record.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - stage_start).count();
    record.finished_at = UtcTimestamp();
    summary.stages.push_back({stage->name(), false, record.seconds, record.summary});
    project.RecordStage(stage->name(), std::move(record));
    nlohmann::json report = project.report();
    report[stage->name()] = summary.stages.back().summary;
    project.SetReport(report);
    project.Save();
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

std::string PipelineSummary::BriefReport() const {
  std::string text;
  for (const StageOutcome& s : stages) {
    char head[96];
    std::snprintf(head, sizeof(head), "  %-10s %8.1f s%s  ", s.name.c_str(), s.seconds,
                  s.reused ? " (cached)" : "         ");
    std::string figures;
    for (const auto& [key, value] : s.summary.items()) {
      if (!value.is_primitive()) continue;
      if (!figures.empty()) figures += ", ";
      figures += key + " " + (value.is_string() ? value.get<std::string>() : value.dump());
    }
    text += head + figures + "\n";
  }
  return text;
}

}  // namespace semap
