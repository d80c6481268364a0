#include "pipeline/segments.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "io/frame_labels.h"
#include "pipeline/check_stage.h"
#include "pipeline/stage.h"

namespace semap {
namespace fs = std::filesystem;

std::string SegmentInfo::GlobalStem(const std::string& stem) const {
  const std::optional<int> frame = FrameOfFileName(stem + ".");
  return frame ? FrameStem(Global(*frame)) : stem;
}

nlohmann::json DescribeSegment(const Dataset& dataset) {
  const int offset = dataset.frame_offset();
  return {
      {"offset", offset},
      {"core",
       {offset + dataset.core().first, offset + std::min(dataset.core().second, dataset.size())}}};
}

namespace {

SegmentInfo ReadSegment(const Project& project) {
  const nlohmann::json& d = project.dataset();
  SegmentInfo info;
  try {
    info.frames = d.at("frames").get<int>();
    info.core_end = info.frames;
    if (d.contains("segment")) {
      const nlohmann::json& s = d["segment"];
      info.offset = s.at("offset").get<int>();
      info.core_first = s.at("core").at(0).get<int>();
      info.core_end = s.at("core").at(1).get<int>();
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(project.manifest_path(), std::string("malformed \"dataset\": ") + e.what());
  }
  if (info.core_first < info.offset || info.core_end > info.offset + info.frames ||
      info.core_first >= info.core_end) {
    throw Error(project.manifest_path(), "\"dataset.segment\" is not a range of its frames");
  }
  return info;
}

// The stage writes into its staging folder, committed whole (Project::BeginStage), so a plain
// copy cannot leave a half-written output. A hard link costs nothing where the file system
// allows it.
void LinkOrCopy(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::remove(to, ec);
  fs::create_hard_link(from, to, ec);
  if (!ec) return;
  fs::copy_file(from, to, ec);
  if (ec) throw Error(to, "cannot copy " + from.string() + " here: " + ec.message());
}

}  // namespace

std::vector<SegmentProject> OpenSegments(const std::vector<fs::path>& dirs,
                                         const Dataset& dataset) {
  if (dataset.is_segment())
    throw Error(dataset.root(), "a merge builds a whole drive, not a segment");
  std::vector<SegmentProject> segments;
  const auto same_path = [](const fs::path& a, const fs::path& b) {
    if (a.empty() || b.empty()) return a.empty() && b.empty();  // no poses file: the dataset's
    const auto normal = [](const fs::path& p) {
      fs::path n = fs::absolute(p).lexically_normal();
      return n.has_filename() ? n : n.parent_path();
    };
    return normal(a) == normal(b);
  };
  // A drive's segments and projects merge into the drive; into an area, its drives' (and the
  // area's own segments).
  std::vector<DatasetDrive> parts = dataset.drives();
  if (dataset.is_area()) parts.push_back({dataset.root(), std::nullopt, 0, dataset.size(), 0});
  const auto text = [](const std::optional<fs::path>& path) {
    return path ? fs::absolute(*path).string() : std::string();
  };
  for (const fs::path& dir : dirs) {
    Project project = Project::Open(dir);
    SegmentInfo info = ReadSegment(project);
    const std::string path = project.dataset().value("path", std::string());
    const auto part = std::find_if(parts.begin(), parts.end(),
                                   [&](const DatasetDrive& d) { return same_path(path, d.root); });
    if (part == parts.end()) {
      std::string names = text(parts.front().root);
      for (size_t i = 1; i < parts.size(); ++i) names += ", " + text(parts[i].root);
      throw Error(project.manifest_path(),
                  "is a project of " + (path.empty() ? "?" : path) + ", not of " + names);
    }
    const int drive_frames = part->end - part->first + part->offset;
    if (info.offset + info.frames > drive_frames) {
      throw Error(project.manifest_path(),
                  "has frames beyond the dataset's " + std::to_string(drive_frames));
    }
    const std::string poses = text(part->poses_path);
    if (!same_path(project.dataset().value("poses_file", std::string()), poses)) {
      throw Error(project.manifest_path(),
                  "ran on the poses '" + project.dataset().value("poses_file", std::string()) +
                      "', the merge on '" + poses + "'");
    }
    const int shift = part->first - part->offset;  // into the merge's numbering
    info.offset += shift;
    info.core_first += shift;
    info.core_end += shift;
    segments.push_back({std::move(project), info});
  }
  if (segments.empty()) throw Error(dataset.root(), "no segments to merge");
  std::sort(segments.begin(), segments.end(), [](const auto& a, const auto& b) {
    return a.segment.core_first < b.segment.core_first;
  });
  int next = 0;
  for (const SegmentProject& s : segments) {
    if (s.segment.core_first != next) {
      throw Error(s.project.manifest_path(),
                  "its own frames start at " + std::to_string(s.segment.core_first) +
                      (s.segment.core_first < next
                           ? ", inside the segment before it"
                           : ", leaving a gap after frame " + std::to_string(next - 1)) +
                      " (the segments' own frames must be disjoint and cover the drive)");
    }
    next = s.segment.core_end;
  }
  if (next != dataset.size()) {
    throw Error(segments.back().project.manifest_path(), "the segments end at frame " +
                                                             std::to_string(next) + " of " +
                                                             std::to_string(dataset.size()));
  }
  return segments;
}

std::vector<int> FramesLeftOut(const StageContext& context) {
  std::vector<int> frames = BadFrames(context.project);
  for (int k = 0; k < context.dataset.size(); ++k) {
    if (!context.dataset.IsCore(k)) frames.push_back(k);
  }
  std::sort(frames.begin(), frames.end());
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  return frames;
}

std::optional<int> FrameOfFileName(const std::string& name) {
  if (name.size() < 7 || name[6] != '.') return std::nullopt;
  if (!std::all_of(name.begin(), name.begin() + 6, [](char c) { return c >= '0' && c <= '9'; })) {
    return std::nullopt;
  }
  return std::stoi(name.substr(0, 6));
}

std::vector<std::string> CopyCoreFrameFiles(const std::vector<SegmentProject>& segments,
                                            const std::string& stage, const fs::path& to_dir) {
  std::vector<std::string> copied;
  for (const SegmentProject& s : segments) {
    const fs::path from = s.project.layout().StageDir(stage);
    if (!fs::is_directory(from)) continue;
    for (const auto& entry : fs::recursive_directory_iterator(from)) {
      if (!entry.is_regular_file()) continue;
      const std::string name = entry.path().filename().string();
      const std::optional<int> local = FrameOfFileName(name);
      if (!local || !s.segment.IsCore(*local)) continue;
      const fs::path relative = fs::relative(entry.path().parent_path(), from) /
                                (FrameStem(s.segment.Global(*local)) + name.substr(6));
      const fs::path target = to_dir / relative;
      fs::create_directories(target.parent_path());
      LinkOrCopy(entry.path(), target);
      copied.push_back(relative.lexically_normal().string());
    }
  }
  std::sort(copied.begin(), copied.end());
  return copied;
}

std::vector<fs::path> SegmentParts(const std::vector<SegmentProject>& segments,
                                   const std::function<fs::path(const ProjectLayout&)>& part) {
  std::vector<fs::path> parts;
  parts.reserve(segments.size());
  for (const SegmentProject& s : segments) parts.push_back(part(s.project.layout()));
  return parts;
}

void NoteMerge(StageRecord& record, const std::vector<SegmentProject>& segments,
               const std::string& stage, const std::string& time_key) {
  record.summary[time_key] =
      std::round(10 * FrameWeightedMean(segments, stage, "/" + time_key)) / 10;
  record.summary["merged_segments"] = segments.size();
}

double FrameWeightedMean(const std::vector<SegmentProject>& segments, const std::string& stage,
                         const std::string& pointer) {
  const nlohmann::json::json_pointer at(pointer);
  double sum = 0, weight = 0;
  for (const SegmentProject& s : segments) {
    const StageRecord* record = s.project.FindStage(stage);
    if (record == nullptr || !record->summary.contains(at) || !record->summary[at].is_number()) {
      return 0;
    }
    const double frames = record->summary.value("frames", 1.0);
    sum += frames * record->summary[at].get<double>();
    weight += frames;
  }
  return weight > 0 ? sum / weight : 0;
}

}  // namespace semap
