#include "pipeline/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <set>

#include "core/checksum.h"
#include "core/error.h"
#include "core/logging.h"
#include "io/frame_labels.h"
#include "pipeline/segments.h"

namespace semap {
namespace fs = std::filesystem;

namespace {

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

// A stage's merge after checking that every segment ran it with the merge's options; a stage
// every segment skipped (summary "skipped": why) is skipped in the merge too.
StageRecord MergeOrSkip(Stage& stage, StageContext& context) {
  int skipped = 0;
  for (const SegmentProject& s : *context.segments) {
    const StageRecord* record = s.project.FindStage(stage.name());
    if (record == nullptr) {
      throw Error(s.project.manifest_path(),
                  "has no " + stage.name() + " stage to merge (run the segment with it)");
    }
    if (record->options != stage.options()) {
      throw Error(s.project.manifest_path(),
                  "ran " + stage.name() +
                      " with other options than the merge's: run the segments and the merge with "
                      "the same options");
    }
    const nlohmann::json stamp = stage.fingerprint(&context.project);
    if (!record->stamp.empty() && !stamp.is_null() && record->stamp["inputs"] != stamp) {
      throw Error(s.project.manifest_path(),
                  "ran " + stage.name() + " on other inputs than the merge's (" +
                      record->stamp["inputs"].dump() + " against " + stamp.dump() +
                      "): a model changed since; run the segment again");
    }
    skipped += record->summary.contains("skipped") && record->summary["skipped"].is_string();
  }
  if (skipped == static_cast<int>(context.segments->size())) {
    StageRecord record;
    record.summary = context.segments->front().project.FindStage(stage.name())->summary;
    return record;
  }
  if (skipped > 0) {
    throw Error(context.project.manifest_path(),
                stage.name() + " was skipped in some segments and not in others");
  }
  return stage.Merge(context);
}

}  // namespace

StageRecord Stage::Merge(StageContext& context) {
  (void)context;
  SEMAP_CHECK(false) << name() << " cannot be merged";
  return {};
}

nlohmann::json FileFingerprint(const fs::path& path) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  const auto time = fs::last_write_time(path, ec).time_since_epoch().count();
  return {{"path", path.string()}, {"bytes", ec ? 0 : size}, {"time", ec ? 0 : time}};
}

nlohmann::json FolderFingerprint(const fs::path& dir) {
  std::error_code ec;
  std::uintmax_t files = 0, bytes = 0;
  fs::file_time_type::rep newest = 0;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::end(it);
       it.increment(ec)) {
    if (!it->is_regular_file(ec)) continue;
    ++files;
    bytes += it->file_size(ec);
    newest = std::max(newest, it->last_write_time(ec).time_since_epoch().count());
  }
  return {{"path", dir.string()}, {"files", files}, {"bytes", bytes}, {"time", newest}};
}

std::optional<StageRecord> SkipWithoutFrameLabels(const std::string& stage, const std::string& spec,
                                                  const StageContext& context) {
  if (spec != "auto" || HasProjectLabels(context.project.dir()) ||
      context.dataset.has_gt_labels()) {
    return std::nullopt;
  }
  const char* why =
      "no frame labels: the project has no labels stage output and the dataset "
      "no ground truth";
  LogWarning(stage + " skipped, " + why +
             ". To get labels, train a model (semap train) and run with it "
             "(semap run --label-model MODEL), or label frames by hand (semap annotate).");
  StageRecord record;
  record.summary = {{"skipped", why}};
  return record;
}

std::string DatasetFingerprint(const Dataset& dataset) {
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "|" + string chains here.
  std::string text = fs::absolute(dataset.root()).string();
  const auto field = [&text](const std::string& value) { text.append("|").append(value); };
  field(std::to_string(dataset.size()));
  for (const FramePaths& f : dataset.frames()) field(f.left.filename().string());
  field(FileStamp(dataset.frames().front().left));
  field(FileStamp(dataset.frames().back().left));
  if (dataset.poses_path()) field(FileStamp(*dataset.poses_path()));
  for (const DatasetDrive& drive :
       dataset.is_area() ? dataset.drives() : std::vector<DatasetDrive>{}) {
    field(fs::absolute(drive.root).string());
    field(std::to_string(drive.first) + ":" + std::to_string(drive.end) + "@" +
          std::to_string(drive.offset));
    if (drive.poses_path) field(FileStamp(*drive.poses_path));
  }
  if (dataset.is_segment()) {
    field(std::to_string(dataset.frame_offset()));
    field(std::to_string(dataset.core().first) + ":" + std::to_string(dataset.core().second));
  }
  return Hex(Fnv1a(text));
}

nlohmann::json DescribeDataset(const Dataset& dataset) {
  const StereoRig& rig = dataset.rig();
  nlohmann::json described = {{"path", fs::absolute(dataset.root()).string()},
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
  if (dataset.poses_path()) described["poses_file"] = fs::absolute(*dataset.poses_path()).string();
  if (dataset.is_segment()) described["segment"] = DescribeSegment(dataset);
  if (dataset.is_area()) {
    nlohmann::json& drives = described["drives"] = nlohmann::json::array();
    for (const DatasetDrive& drive : dataset.drives()) {
      nlohmann::json& d =
          drives.emplace_back(nlohmann::json{{"path", fs::absolute(drive.root).string()},
                                             {"first", drive.first},
                                             {"end", drive.end},
                                             {"offset", drive.offset}});
      if (drive.poses_path) d["poses_file"] = fs::absolute(*drive.poses_path).string();
    }
  }
  return described;
}

void Pipeline::Add(std::unique_ptr<Stage> stage) {
  SEMAP_CHECK(stage != nullptr);
  stages_.push_back(std::move(stage));
}

std::set<std::string> Pipeline::Selected(const std::vector<std::string>& only) const {
  std::set<std::string> selected;
  for (const auto& stage : stages_) {
    if (only.empty()) selected.insert(stage->name());
  }
  for (const std::string& name : only) {
    const bool known = std::any_of(stages_.begin(), stages_.end(),
                                   [&](const auto& s) { return s->name() == name; });
    if (!known) throw Error("unknown stage '" + name + "'");
    selected.insert(name);
  }
  // Inputs come before their consumers: one pass from the back closes the set.
  for (auto it = stages_.rbegin(); it != stages_.rend(); ++it) {
    if (!selected.count((*it)->name())) continue;
    for (const std::string& input : (*it)->inputs()) selected.insert(input);
  }
  return selected;
}

std::vector<StagePlan> Pipeline::Plan(const Dataset& dataset, const Project* project,
                                      const PipelineOptions& options) const {
  const std::set<std::string> selected = Selected(options.only);
  const auto named = [&](const std::string& name) {
    return options.only.empty() ||
           std::find(options.only.begin(), options.only.end(), name) != options.only.end();
  };
  const std::string fingerprint = DatasetFingerprint(dataset);
  // A merged stage stands for its segments' records: re-running or re-splitting a segment
  // changes the merge's key (and so the keys of the stages that read it).
  std::vector<std::pair<std::string, Project>> segments;
  for (const fs::path& dir : options.merge_from) {
    segments.emplace_back(fs::absolute(dir).lexically_normal().string(), Project::Open(dir));
  }
  std::sort(segments.begin(), segments.end(),  // in any order
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::map<std::string, std::string> keys;  // of the stages valid or to run
  std::vector<StagePlan> plan;
  for (const auto& stage : stages_) {
    StagePlan& step = plan.emplace_back();
    step.name = stage->name();
    std::string key_text = fingerprint;
    const auto field = [&key_text](const std::string& value) {
      key_text.append("|").append(value);  // not "|" + value: GCC 12's false -Wrestrict
    };
    field(stage->name());
    field(stage->options().dump());
    if (const nlohmann::json stamp = stage->fingerprint(project); !stamp.is_null())
      field(stamp.dump());
    if (stage->mergeable()) {
      for (const auto& [dir, segment] : segments) {
        const StageRecord* record = segment.FindStage(stage->name());
        field("merge:" + dir + ":" + (record != nullptr ? record->key : std::string("none")));
      }
    }
    bool inputs_ready = true;
    for (const std::string& input : stage->inputs()) {
      inputs_ready = inputs_ready && keys.count(input) > 0;
      if (inputs_ready) field(keys[input]);
    }
    // An input neither valid nor run: the stage was not asked for (Selected holds the inputs).
    SEMAP_CHECK(inputs_ready || !selected.count(stage->name()))
        << stage->name() << " needs a stage that runs after it";
    if (!inputs_ready) continue;  // kNotRun
    for (const std::string& input : stage->optional_inputs()) {
      if (keys.count(input)) field(input + ":" + keys[input]);
    }
    step.key = Hex(Fnv1a(key_text));
    const StageRecord* cached = project ? project->FindStage(stage->name()) : nullptr;
    if (cached != nullptr && cached->key == step.key && !(options.force && named(step.name))) {
      step.action = StagePlan::Action::kReuse;
    } else if (selected.count(stage->name())) {
      step.action = StagePlan::Action::kRun;
      step.replaces = cached != nullptr;
    } else {
      continue;  // kNotRun: not asked for, and not needed
    }
    keys[stage->name()] = step.key;
  }
  return plan;
}

PipelineSummary Pipeline::Run(const Dataset& dataset, const fs::path& project_dir,
                              const PipelineOptions& options, Progress& progress) const {
  Selected(options.only);  // unknown stages are an error before the project is touched
  std::vector<SegmentProject> segments;  // and so are segments that do not make the drive
  if (!options.merge_from.empty()) segments = OpenSegments(options.merge_from, dataset);
  for (const SegmentProject& s : segments) {
    if (fs::exists(project_dir) && fs::equivalent(s.project.dir(), project_dir)) {
      throw Error(project_dir, "is one of the segments it would merge");
    }
  }
  const auto start = std::chrono::steady_clock::now();
  const bool is_new = !Project::Exists(project_dir);
  Project project = Project::OpenOrCreate(project_dir);
  project.RemoveLeftovers();
  project.SetDataset(DescribeDataset(dataset));
  if (is_new) project.Save();  // a project from the start, even if its first stage is cancelled
  const std::vector<StagePlan> plan = Plan(dataset, &project, options);
  PipelineSummary summary;
  for (size_t i = 0; i < stages_.size(); ++i) {
    const Stage& stage = *stages_[i];
    const StagePlan& step = plan[i];
    if (step.action == StagePlan::Action::kNotRun) continue;
    if (step.action == StagePlan::Action::kReuse) {
      const StageRecord* cached = project.FindStage(step.name);
      summary.stages.push_back({step.name, true, cached->seconds, cached->summary});
      continue;
    }
    LogInfo("stage " + step.name + ": " + stage.description());
    const auto stage_start = std::chrono::steady_clock::now();
    project.BeginStage(step.name);
    StageRecord record;
    try {
      StageContext context{dataset, project, progress, segments.empty() ? nullptr : &segments};
      const bool merge = !segments.empty() && stage.mergeable();
      if (merge)
        LogInfo("stage " + step.name + ": merged from " + std::to_string(segments.size()) +
                " segments");
      record = merge ? MergeOrSkip(*stages_[i], context) : stages_[i]->Run(context);
    } catch (...) {
      project.AbortStage();  // the previous outputs and their record stay
      throw;
    }
    record.key = step.key;
    record.options = stage.options();
    if (const nlohmann::json stamp = stage.fingerprint(&project); !stamp.is_null()) {
      record.stamp = {{"inputs", stamp}};
    }
    record.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - stage_start).count();
    record.finished_at = UtcTimestamp();
    summary.stages.push_back({step.name, false, record.seconds, record.summary});
    project.CommitStage(step.name, std::move(record));
    nlohmann::json report = project.report();
    report[step.name] = summary.stages.back().summary;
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
