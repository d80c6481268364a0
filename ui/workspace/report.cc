#include "ui/workspace/report.h"

#include <cmath>
#include <functional>
#include <tuple>

#include "core/error.h"
#include "eval/odometry_metrics.h"
#include "io/kitti.h"
#include "ui/workspace/report_sections.h"

namespace semap::ui::report {
namespace fs = std::filesystem;

namespace {

// The stages in the order `semap run` runs them, for the time chart.
constexpr const char* kStageOrder[] = {
    stage_names::kCheck,     stage_names::kOdometry, stage_names::kDepth,      stage_names::kLabels,
    stage_names::kFusion,    stage_names::kOctree,   stage_names::kSemantic3d, stage_names::kExport,
    stage_names::kGroundmap, stage_names::kRecursive};

Section RunSection(const SceneModel& model, const Project& project) {
  Section s;
  s.facts.emplace_back("project", project.dir().string());
  if (model.dataset()) {
    const Dataset& d = *model.dataset();
    s.facts.emplace_back("dataset", d.root().string() + " (" + d.kind() + ")");
    s.facts.emplace_back("frames", std::to_string(d.size()) + " of " +
                                       std::to_string(d.image_size().width) + "x" +
                                       std::to_string(d.image_size().height));
  }
  if (const StageRecord* check = project.FindStage(stage_names::kCheck)) {
    AddFacts(s, check->summary, {{"path_m", "path length", 1, "m"}});
  }
  Chart times{.id = "stage_times",
              .title = "Time per stage",
              .x_label = "stage",
              .y_label = "time (s)",
              .kind = Chart::Kind::kCategories};
  Series seconds{.name = "run time", .color = kFirstColor, .style = Series::Style::kBars};
  double total = 0;
  for (const char* stage : kStageOrder) {
    const StageRecord* record = project.FindStage(stage);
    if (record == nullptr) continue;
    times.categories.emplace_back(stage);
    seconds.y.push_back(record->seconds);
    total += record->seconds;
  }
  times.series.push_back(std::move(seconds));
  s.facts.emplace_back(
      "stages", std::to_string(times.categories.size()) + ", " + Fixed(total, 1, "s") + " in all");
  if (!times.categories.empty()) s.charts.push_back(std::move(times));
  return s;
}

Series CameraPath(const std::vector<Pose>& poses, const std::string& name, const Rgb& color) {
  Series path{.name = name, .color = color};
  for (const Pose& pose : poses) {
    path.x.push_back(pose.translation().x());
    path.y.push_back(pose.translation().z());
  }
  return path;
}

Section OdometrySection(const SceneModel& model, const Project& project) {
  const StageRecord& record = *project.FindStage(stage_names::kOdometry);
  const nlohmann::json& summary = record.summary;
  Section s;
  AddFacts(s, summary,
           {{"translation_error_pct", "translation error", 3, "%"},
            {"rotation_error_deg_per_m", "rotation error", 5, "deg/m"},
            {"ate_rmse_m", "absolute trajectory error (RMSE)", 3, "m"},
            {"lost", "frames lost", 0, ""},
            {"mean_inliers", "mean PnP inliers", 0, ""},
            {"ms_per_frame", "time per frame", 1, "ms"}});
  const std::vector<Pose> estimate = ReadKittiPoses(project.layout().OdometryPoses());
  Chart path{.id = "trajectory",
             .title = "Trajectory from above",
             .x_label = "x, right (m)",
             .y_label = "z, forward (m)",
             .equal_axes = true};
  const bool truth = model.dataset() && model.dataset()->has_poses() &&
                     model.dataset()->poses().size() == estimate.size();
  if (truth) {  // wider, so that it shows under an estimate that follows it closely
    path.series.push_back(CameraPath(model.dataset()->poses(), "ground truth", kTruthColor));
    path.series.back().width = 6;
  }
  path.series.push_back(CameraPath(estimate, "odometry", kFirstColor));
  path.frame_x = path.series.back().x;
  path.frame_y = path.series.back().y;
  Series lost{.name = "lost frames", .color = kWrongColor, .style = Series::Style::kPoints};
  if (summary.contains("failures")) {
    for (const auto& failure : summary["failures"]) {
      const int frame = failure.value("frame", -1);
      if (frame < 0 || frame >= static_cast<int>(estimate.size())) continue;
      lost.x.push_back(estimate[frame].translation().x());
      lost.y.push_back(estimate[frame].translation().z());
    }
  }
  if (!lost.x.empty()) path.series.push_back(std::move(lost));
  s.charts.push_back(std::move(path));
  if (!truth || estimate.size() < 2) {
    s.note = !model.dataset() ? "The project's dataset is not there: no drift by segment length."
             : !model.dataset()->has_poses()
                 ? "The dataset has no ground-truth poses: no drift by segment length."
             : estimate.size() < 2
                 ? "Fewer than two poses: no drift by segment length."
                 : "The odometry's poses are not one per dataset frame: no drift by segment "
                   "length.";
    return s;
  }
  const OdometryMetrics m = EvaluateOdometry(model.dataset()->poses(), estimate);
  Chart drift{.id = "drift_translation",
              .title = "Translation error by segment length",
              .x_label = "segment length (m)",
              .y_label = "translation error (%)"};
  drift.series.push_back(
      {.name = "odometry", .x = m.lengths_m, .y = m.length_translation_pct, .color = kFirstColor});
  Chart turn{.id = "drift_rotation",
             .title = "Rotation error by segment length",
             .x_label = "segment length (m)",
             .y_label = "rotation error (deg/m)"};
  turn.series.push_back({.name = "odometry",
                         .x = m.lengths_m,
                         .y = m.length_rotation_deg_per_m,
                         .color = kFirstColor});
  s.charts.push_back(std::move(drift));
  s.charts.push_back(std::move(turn));
  if (m.path_length_m <= 100) {
    s.note =
        "The path is shorter than KITTI's shortest segment (100 m): the lengths are 1/8 to "
        "8/8 of the path.";
  }
  return s;
}

}  // namespace

const Section* Report::Find(const std::string& id) const {
  for (const Section& s : sections) {
    if (s.id == id) return &s;
  }
  return nullptr;
}

std::string ChartFile(const Chart& chart) { return chart.id + ".png"; }

Chart MarkFrame(const Chart& chart, int frame) {
  Chart marked = chart;
  if (frame < 0 || frame >= static_cast<int>(chart.frame_x.size()) ||
      frame >= static_cast<int>(chart.frame_y.size()) || !std::isfinite(chart.frame_x[frame]) ||
      !std::isfinite(chart.frame_y[frame])) {
    return marked;
  }
  marked.series.push_back({.name = "this frame",
                           .x = {chart.frame_x[frame]},
                           .y = {chart.frame_y[frame]},
                           .color = kWrongColor,
                           .style = Series::Style::kPoints});
  return marked;
}

std::vector<std::string> ReportLinks(const Report& report) {
  std::vector<std::string> links;
  for (const Section& s : report.sections) {
    for (const Chart& c : s.charts) links.push_back(ChartFile(c));
    for (const Picture& p : s.pictures) links.push_back(p.file);
    for (const Shot& shot : s.shots) links.push_back(shot.file);
  }
  return links;
}

Report BuildReport(const SceneModel& model, const fs::path& out_dir, const ReportOptions& options,
                   Progress& progress) {
  if (!model.project_dir()) {
    throw Error(model.source(),
                "is not a project folder (no manifest.json): run `semap run` first");
  }
  const Project project = Project::Open(*model.project_dir());
  if (options.pictures) fs::create_directories(out_dir);
  Report report;
  report.title = "Semap report: " + project.dir().filename().string();
  // One section per stage the project has: the run first, then the stages (the recursive
  // labeller beside the image labels), the hand labels last. A stage that skipped itself, or whose
  // outputs cannot be read, keeps its section with a note saying why, and the rest of the report
  // still comes out.
  const std::string annotations = stage_names::kAnnotations;
  const std::vector<std::tuple<std::string, const char*, std::function<Section()>>> builders = {
      {"run", "Dataset and run", [&] { return RunSection(model, project); }},
      {stage_names::kOdometry, "Odometry", [&] { return OdometrySection(model, project); }},
      {stage_names::kDepth, "Depth",
       [&] { return DepthSection(model, project, out_dir, options, progress); }},
      {stage_names::kLabels, "Image labels",
       [&] { return LabelsSection(model, project, options); }},
      {stage_names::kRecursive, "Recursive labeller", [&] { return RecursiveSection(project); }},
      {stage_names::kFusion, "Fused surface", [&] { return FusionSection(project); }},
      {stage_names::kOctree, "Semantic octree", [&] { return OctreeSection(project); }},
      {stage_names::kSemantic3d, "Labelled mesh",
       [&] { return Semantic3dSection(model, project); }},
      {stage_names::kExport, "Ground truth exported from the labelled mesh",
       [&] { return ExportSection(project); }},
      {stage_names::kGroundmap, "Ground map",
       [&] { return GroundMapSection(model, project, out_dir, options); }},
      {annotations, "Hand labels", [&] { return AnnotationSection(model, project); }}};
  progress.BeginStage("report", static_cast<int64_t>(builders.size()));
  for (const auto& [id, title, build] : builders) {
    progress.Advance();
    const StageRecord* record = project.FindStage(id);
    const bool present =
        id == "run" || record != nullptr ||
        (id == annotations && fs::is_directory(project.layout().AnnotationLabelsDir()));
    if (!present) continue;
    Section section;
    // A stage that did not run records why as "skipped" (fusion and octree count their skipped
    // frames there, as a number).
    if (record != nullptr && record->summary.contains("skipped") &&
        record->summary["skipped"].is_string()) {
      section.note =
          "The stage skipped itself: " + record->summary["skipped"].get<std::string>() + ".";
    } else {
      try {
        section = build();
      } catch (const Cancelled&) {
        throw;
      } catch (const std::exception& e) {  // semap::Error, and a JSON or OpenCV surprise
        section = {};
        section.note = std::string("Its outputs cannot be read: ") + e.what();
      }
    }
    section.id = id;
    section.title = title;
    report.sections.push_back(std::move(section));
  }
  progress.EndStage();
  return report;
}

}  // namespace semap::ui::report
