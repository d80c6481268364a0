#include "pipeline/check_stage.h"

#include <cmath>
#include <exception>
#include <map>

#include "core/error.h"
#include "core/logging.h"
#include "io/atomic_file.h"
#include "pipeline/segments.h"

namespace semap {

StageRecord CheckStage::Run(StageContext& context) {
  const Dataset& dataset = context.dataset;
  const int n = dataset.size();
  std::vector<std::string> problems(n);
  context.progress.BeginStage("check", n);
  const FrameParts parts{.left = true, .right = true, .ground_truth = true};
  // A bad frame is a problem to record; anything else (no memory, a bug) stops the stage after
  // the loop: no exception may leave an OpenMP region.
  std::vector<std::exception_ptr> failures(n);
#pragma omp parallel for schedule(dynamic, 4)
  for (int i = 0; i < n; ++i) {
    if (context.progress.cancelled()) continue;
    try {
      dataset.LoadFrame(i, parts);
    } catch (const Error& e) {
      problems[i] = e.what();
    } catch (...) {
      failures[i] = std::current_exception();
    }
    context.progress.TryAdvance();
  }
  for (const std::exception_ptr& failure : failures) {
    if (failure) std::rethrow_exception(failure);
  }
  context.progress.ThrowIfCancelled();
  context.progress.EndStage();

  nlohmann::json bad = nlohmann::json::array();
  for (int i = 0; i < n; ++i) {
    if (problems[i].empty()) continue;
    LogWarning("frame " + std::to_string(i) + " skipped: " + problems[i]);
    bad.push_back({{"frame", i}, {"problem", problems[i]}});
  }
  return Record(context, bad);
}

StageRecord CheckStage::Merge(StageContext& context) {
  std::map<int, nlohmann::json> bad;
  for (const SegmentProject& s : *context.segments) {
    const auto path = s.project.layout().BadFrames();
    const auto j = nlohmann::json::parse(ReadFileBytes(path), nullptr, false);
    if (j.is_discarded()) throw Error(path, "invalid JSON");
    try {
      for (const auto& entry : j) {
        const int frame = s.segment.Global(entry.at("frame").get<int>());
        bad[frame] = {{"frame", frame}, {"problem", entry.at("problem")}};
      }
    } catch (const nlohmann::json::exception& e) {
      throw Error(path, std::string("malformed bad-frame list: ") + e.what());
    }
  }
  nlohmann::json list = nlohmann::json::array();
  for (auto& [frame, entry] : bad) list.push_back(std::move(entry));
  return Record(context, list);
}

StageRecord CheckStage::Record(StageContext& context, const nlohmann::json& bad) const {
  const int n = context.dataset.size();
  if (static_cast<int>(bad.size()) == n) {
    throw Error(context.dataset.root(),
                "no frame could be read; first problem: " + bad[0]["problem"].get<std::string>());
  }
  context.project.StageDir(name());
  const ProjectLayout& layout = context.project.layout();
  WriteTextFileAtomically(layout.BadFrames(), bad.dump(2) + "\n");
  StageRecord record;
  record.outputs = {layout.Relative(layout.BadFrames())};
  record.summary = {{"frames", n}, {"bad_frames", bad.size()}};
  if (context.dataset.has_poses()) {
    double path_m = 0;  // each drive's own: an area's drives do not join end to start
    for (const DatasetDrive& drive : context.dataset.drives()) {
      const std::vector<Pose>& poses = context.dataset.poses();
      path_m += PathLength({poses.begin() + drive.first, poses.begin() + drive.end});
    }
    record.summary["path_m"] = std::round(path_m);
  }
  return record;
}

std::vector<int> BadFrames(const Project& project) {
  std::vector<int> frames;
  if (!project.Has(stage_names::kCheck)) return frames;
  const auto path = project.layout().BadFrames();
  const auto j = nlohmann::json::parse(ReadFileBytes(path), nullptr, false);
  if (j.is_discarded()) throw Error(path, "invalid JSON");
  for (const auto& entry : j) frames.push_back(entry.at("frame").get<int>());
  return frames;
}

}  // namespace semap
