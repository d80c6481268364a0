// The report's sections of the geometric stages: depth, fusion, octree, labelled mesh, export
// and ground map.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "core/error.h"
#include "groundmap/groundmap_file.h"
#include "io/image_io.h"
#include "io/json_fields.h"
#include "io/pfm.h"
#include "semantic3d/gt_export.h"
#include "ui/workspace/image_compose.h"
#include "ui/workspace/report_sections.h"

namespace semap::ui::report {
namespace fs = std::filesystem;

std::string Fixed(double value, int digits, const std::string& unit) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.*f", digits, value);
  return unit.empty() ? std::string(text) : std::string(text) + " " + unit;
}

void AddFacts(Section& section, const nlohmann::json& summary, std::initializer_list<Fact> facts) {
  for (const Fact& f : facts) {
    const auto it = summary.find(f.key);
    if (it == summary.end()) continue;
    if (it->is_number()) {
      section.facts.emplace_back(f.name, Fixed(it->get<double>(), f.digits, f.unit));
    } else if (it->is_string()) {
      section.facts.emplace_back(f.name, it->get<std::string>());
    }
  }
}

namespace {

constexpr double kHistogramTopPct = 20;  // relative depth errors above this share one bin
constexpr double kHistogramBinPct = 0.5;
constexpr double kErrorMapTopPct = 10;  // the error map's colour scale ends here
constexpr double kDepthMapTopM = 50;    // and the depth map's (as the viewer's default)

// The frames to sample: `count` of `frames`, evenly spread, first and last included.
std::vector<int> Spread(int frames, int count) {
  std::vector<int> out;
  if (frames <= 0) return out;
  count = std::clamp(count, 1, frames);
  for (int k = 0; k < count; ++k) {
    out.push_back(count == 1 ? frames / 2
                             : static_cast<int>(std::lround(k * (frames - 1.0) / (count - 1))));
  }
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// Whether a frame's two depth maps can be compared pixel by pixel.
bool Comparable(const cv::Mat& predicted, const cv::Mat& truth) {
  return !predicted.empty() && predicted.type() == CV_32FC1 && truth.type() == CV_32FC1 &&
         predicted.size() == truth.size();
}

// |predicted - true| / true in percent where both are known, else NaN (Comparable maps).
cv::Mat RelativeErrorPct(const cv::Mat& predicted, const cv::Mat& truth) {
  cv::Mat error(truth.size(), CV_32FC1, cv::Scalar(std::nanf("")));
  for (int v = 0; v < truth.rows; ++v) {
    const float* p = predicted.ptr<float>(v);
    const float* t = truth.ptr<float>(v);
    float* e = error.ptr<float>(v);
    for (int u = 0; u < truth.cols; ++u) {
      if (p[u] > 0 && t[u] > 0 && std::isfinite(p[u]) && std::isfinite(t[u])) {
        e[u] = 100 * std::abs(p[u] - t[u]) / t[u];
      }
    }
  }
  return error;
}

// Errors 0 .. kErrorMapTopPct through the inferno colour map; unknown pixels grey.
cv::Mat ErrorColorMap(const cv::Mat& error_pct) {
  cv::Mat scaled, colored;
  error_pct.convertTo(scaled, CV_8UC1, 255 / kErrorMapTopPct);
  cv::applyColorMap(scaled, colored, cv::COLORMAP_INFERNO);
  colored.setTo(cv::Scalar(128, 128, 128), error_pct != error_pct);  // NaN: no truth or depth
  return colored;
}

// The frame's image, its depth and its error against the truth, stacked.
cv::Mat DepthPanels(const FrameImages& frame, const cv::Mat& error_pct) {
  std::vector<cv::Mat> panels;
  cv::Mat left = frame.left.channels() == 3 ? frame.left.clone() : cv::Mat();
  if (left.empty()) cv::cvtColor(frame.left, left, cv::COLOR_GRAY2BGR);
  Caption(left, "frame " + std::to_string(frame.index));
  panels.push_back(left);
  cv::Mat depth = DepthColorMap(frame.pred_depth, kDepthMapTopM);
  Caption(depth, "depth, 0 (blue) to " + Fixed(kDepthMapTopM, 0, "m") + " (red)");
  panels.push_back(depth);
  if (!error_pct.empty()) {
    cv::Mat error = ErrorColorMap(error_pct);
    Caption(error, "relative error, 0 (black) to " + Fixed(kErrorMapTopPct, 0, "%") +
                       " (yellow); no truth or no depth: grey");
    panels.push_back(error);
  }
  cv::Mat stacked;
  cv::vconcat(panels, stacked);
  return stacked;
}

}  // namespace

std::optional<Chart> BandChart(const nlohmann::json& bands, const std::string& id,
                               const std::string& title, const std::string& series) {
  Chart chart{.id = id,
              .title = title,
              .x_label = "distance from the path",
              .y_label = "right (%)",
              .kind = Chart::Kind::kCategories};
  Series right{.name = series, .color = kFirstColor, .style = Series::Style::kBars};
  for (const auto& band : bands) {
    if (band.value("count", 0) == 0) continue;
    chart.categories.push_back(Fixed(band.value("min_m", 0.0), 0, "") + "-" +
                               Fixed(band.value("max_m", 0.0), 0, "m"));
    right.y.push_back(band.value("share_pct", 0.0));
  }
  if (chart.categories.empty()) return std::nullopt;
  chart.series.push_back(std::move(right));
  return chart;
}

Section DepthSection(const SceneModel& model, const Project& project, const fs::path& out_dir,
                     const ReportOptions& options, Progress& progress) {
  const nlohmann::json& summary = project.FindStage(stage_names::kDepth)->summary;
  Section s;
  AddFacts(s, summary,
           {{"median_rel_error_pct", "median relative error", 2, "%"},
            {"bad_2px_pct", "disparities off by more than 2 px", 1, "%"},
            {"valid_pct", "pixels with depth", 1, "%"},
            {"consistency_dropped_pct", "dropped by the multi-view test", 1, "%"},
            {"sgbm_ms_per_frame", "SGBM per frame", 0, "ms"},
            {"refine_ms_per_frame", "confidence per frame", 0, "ms"},
            {"consistency_ms_per_frame", "multi-view test per frame", 0, "ms"}});
  if (summary.contains("bands")) {
    Chart bands{.id = "depth_bands",
                .title = "Depth error by distance",
                .x_label = "distance band",
                .y_label = "relative error (%)",
                .kind = Chart::Kind::kCategories};
    Series median{.name = "median", .color = kFirstColor, .style = Series::Style::kBars};
    Series p90{.name = "90th percentile", .color = kSecondColor, .style = Series::Style::kBars};
    for (const auto& band : summary["bands"]) {
      if (band.value("pixels", 1) == 0) continue;  // no truth in this band: no figure
      bands.categories.push_back(Fixed(band.value("min_m", 0.0), 0, "") + "-" +
                                 Fixed(band.value("max_m", 0.0), 0, "m"));
      median.y.push_back(band.value("median_rel_error_pct", 0.0));
      p90.y.push_back(band.value("p90_rel_error_pct", 0.0));
    }
    bands.series = {std::move(median), std::move(p90)};
    s.charts.push_back(std::move(bands));
  }
  if (!model.dataset() || !options.pictures) return s;
  const int frames = model.num_frames();
  const int shown = std::clamp(options.frame.value_or(frames / 2), 0, std::max(0, frames - 1));
  const bool truth = model.dataset()->has_gt_depth();
  if (truth) {
    const int bins = static_cast<int>(kHistogramTopPct / kHistogramBinPct) + 1;
    std::vector<double> counts(bins, 0);
    double total = 0;
    const std::vector<int> sample = Spread(frames, options.depth_frames);
    for (int frame : sample) {
      progress.ThrowIfCancelled();
      const FrameImages images = model.LoadFrame(frame);
      if (!Comparable(images.pred_depth, images.gt_depth)) continue;
      const cv::Mat error = RelativeErrorPct(images.pred_depth, images.gt_depth);
      for (int v = 0; v < error.rows; ++v) {
        for (const float* e = error.ptr<float>(v); e != error.ptr<float>(v) + error.cols; ++e) {
          if (!std::isfinite(*e)) continue;
          const float bin =
              std::min(static_cast<float>(bins - 1), *e / static_cast<float>(kHistogramBinPct));
          counts[static_cast<int>(bin)] += 1;
          total += 1;
        }
      }
    }
    if (total > 0) {
      Chart histogram{.id = "depth_error_histogram",
                      .title = "Relative depth error",
                      .x_label = "relative error (%)",
                      .y_label = "share of the pixels (%)"};
      Series share{.name = std::to_string(sample.size()) + " frames",
                   .color = kFirstColor,
                   .style = Series::Style::kBars};
      for (int b = 0; b + 1 < bins; ++b) {
        share.x.push_back((b + 0.5) * kHistogramBinPct);
        share.y.push_back(100 * counts[b] / total);
      }
      histogram.series.push_back(std::move(share));
      histogram.caption = Fixed(100 * counts.back() / total, 1, "%") +
                          " of the depths are off by more than " + Fixed(kHistogramTopPct, 0, "%") +
                          " (not drawn).";
      s.charts.push_back(std::move(histogram));
    }
  }
  const FrameImages images = model.LoadFrame(shown);
  if (!images.pred_depth.empty() && !images.left.empty()) {
    const cv::Mat error = truth && !images.gt_depth.empty()
                              ? RelativeErrorPct(images.pred_depth, images.gt_depth)
                              : cv::Mat();
    WriteImage(out_dir / "depth_frame.png", DepthPanels(images, error));
    s.pictures.push_back({"depth_frame.png", "Frame " + std::to_string(shown) +
                                                 ": the image, its depth map and its error."});
  }
  return s;
}

Section FusionSection(const Project& project) {
  Section s;
  AddFacts(s, project.FindStage(stage_names::kFusion)->summary,
           {{"accuracy_pct", "accuracy (vertices within 1.5 voxels of the world)", 1, "%"},
            {"completeness_pct", "completeness (visible world within 1.5 voxels)", 1, "%"},
            {"faces", "faces", 0, ""},
            {"tiles", "tiles", 0, ""},
            {"integration_ms_per_frame", "integration per frame", 1, "ms"}});
  const nlohmann::json& summary = project.FindStage(stage_names::kFusion)->summary;
  if (summary.contains("bands")) {
    Chart bands{.id = "fusion_bands",
                .title = "Fused surface by distance from the path",
                .x_label = "distance from the path",
                .y_label = "share (%)",
                .kind = Chart::Kind::kCategories};
    Series accuracy{.name = "accuracy", .color = kFirstColor, .style = Series::Style::kBars};
    Series completeness{
        .name = "completeness", .color = kSecondColor, .style = Series::Style::kBars};
    for (const auto& band : summary["bands"]) {
      // A figure of no points would read as 0 %: only bands with both.
      if (band.value("vertices", 0) == 0 || band.value("surface_samples", 0) == 0) continue;
      bands.categories.push_back(Fixed(band.value("min_m", 0.0), 0, "") + "-" +
                                 Fixed(band.value("max_m", 0.0), 0, "m"));
      accuracy.y.push_back(band.value("accuracy_pct", 0.0));
      completeness.y.push_back(band.value("completeness_pct", 0.0));
    }
    bands.series = {std::move(accuracy), std::move(completeness)};
    bands.caption =
        "Accuracy: the mesh's vertices within 1.5 voxels of the world; completeness: "
        "the world's visible surface within 1.5 voxels of the mesh; by horizontal "
        "distance to the nearest camera.";
    if (!bands.categories.empty()) s.charts.push_back(std::move(bands));
  }
  s.shots.push_back({.file = "fusion_mesh.png",
                     .view = "mesh",
                     .coloring = "height",
                     .mesh = stage_names::kFusion,
                     .caption = "The fused mesh, coloured by height."});
  return s;
}

Section OctreeSection(const Project& project) {
  Section s;
  AddFacts(s, project.FindStage(stage_names::kOctree)->summary,
           {{"occupied_near_surface_pct", "occupied leaves near the world's surface", 1, "%"},
            {"free_off_surface_pct", "free leaves off it", 1, "%"},
            {"labels_before_crf_accuracy_pct", "labels right before the CRF", 1, "%"},
            {"labels_after_crf_accuracy_pct", "labels right after the CRF", 1, "%"},
            {"occupied_leaves", "occupied leaves", 0, ""},
            {"memory_mb", "memory", 1, "MB"}});
  const nlohmann::json& summary = project.FindStage(stage_names::kOctree)->summary;
  if (summary.contains("occupied_near_surface_bands")) {
    if (auto chart = BandChart(summary["occupied_near_surface_bands"], "octree_bands",
                               "Occupied leaves near the surface by distance from the path",
                               "occupied leaves")) {
      s.charts.push_back(std::move(*chart));
    }
  }
  s.shots.push_back({.file = "octree.png",
                     .view = "octree",
                     .caption = "The occupied leaves, coloured by class."});
  return s;
}

Section Semantic3dSection(const SceneModel& model, const Project& project) {
  Section s;
  AddFacts(s, project.FindStage(stage_names::kSemantic3d)->summary,
           {{"faces_vs_world_global_pct", "faces right against the world", 1, "%"},
            {"mesh_global_pct", "reprojected into the frames: right", 1, "%"},
            {"mesh_mean_iou_pct", "reprojected: mean IoU", 1, "%"},
            {"image_labels_global_pct", "the frame labels it was made from: right", 1, "%"},
            {"coverage_pct", "ground-truth pixels covered", 1, "%"},
            {"labels", "frame labels", 0, ""}});
  const nlohmann::json& summary = project.FindStage(stage_names::kSemantic3d)->summary;
  if (summary.contains("faces_vs_world_bands")) {
    if (auto chart = BandChart(summary["faces_vs_world_bands"], "semantic3d_bands",
                               "Faces against the world by distance from the path", "faces")) {
      s.charts.push_back(std::move(*chart));
    }
  }
  s.shots.push_back({.file = "labelled_mesh.png",
                     .view = "mesh",
                     .mesh = stage_names::kSemantic3d,
                     .caption = "The labelled mesh."});
  s.legend = model.labels().classes();
  return s;
}

Section ExportSection(const Project& project) {
  Section s;
  AddFacts(s, project.FindStage(stage_names::kExport)->summary,
           {{"agreement_pct", "agreement with the frames' ground truth", 2, "%"},
            {"coverage_pct", "pixels covered", 1, "%"},
            {"holes_covered", "holes covered", 0, ""},
            {"mesh", "mesh", 0, ""}});
  const fs::path file = GtExportLayout(project.layout().StageDir(stage_names::kExport)).Summary();
  if (!fs::exists(file)) return s;
  const nlohmann::json exported = json::ReadFile(file);
  if (!exported.contains("per_frame")) return s;
  Chart per_frame{.id = "export_per_frame",
                  .title = "Exported labels per frame",
                  .x_label = "frame",
                  .y_label = "share (%)"};
  Series agreement{.name = "agreement with the truth", .color = kFirstColor};
  Series coverage{.name = "pixels covered", .color = kSecondColor};
  for (const auto& f : exported["per_frame"]) {
    const double frame = f.value("frame", 0);
    // -1: the frame has no truth to agree with (semantic3d/gt_export.h).
    if (f.contains("agreement") && f["agreement"].is_number() &&
        f["agreement"].get<double>() >= 0) {
      agreement.x.push_back(frame);
      agreement.y.push_back(100 * f["agreement"].get<double>());
    }
    if (f.value("coverage", -1.0) >= 0) {
      coverage.x.push_back(frame);
      coverage.y.push_back(100 * f.value("coverage", 0.0));
    }
  }
  if (!agreement.x.empty()) {
    const auto frames = static_cast<size_t>(agreement.x.back()) + 1;
    per_frame.frame_x.assign(frames, std::nan(""));
    per_frame.frame_y.assign(frames, std::nan(""));
    for (size_t i = 0; i < agreement.x.size(); ++i) {
      const auto f = static_cast<size_t>(agreement.x[i]);
      if (f < frames) per_frame.frame_x[f] = agreement.x[i], per_frame.frame_y[f] = agreement.y[i];
    }
    per_frame.series.push_back(std::move(agreement));
  }
  per_frame.series.push_back(std::move(coverage));
  s.charts.push_back(std::move(per_frame));
  return s;
}

Section GroundMapSection(const SceneModel& model, const Project& project, const fs::path& out_dir,
                         const ReportOptions& options) {
  Section s;
  AddFacts(s, project.FindStage(stage_names::kGroundmap)->summary,
           {{"top_down_pct", "right from above", 1, "%"},
            {"vehicle_iou", "vehicle IoU from above", 3, ""},
            {"shadow_pct", "vehicle shadows over open ground", 2, "% of the cells"},
            {"global_pct", "right, back-projected into the frames", 1, "%"},
            {"observed_cells", "observed cells", 0, ""},
            {"vote_ms_per_frame", "vote per frame", 1, "ms"}});
  const nlohmann::json& summary = project.FindStage(stage_names::kGroundmap)->summary;
  if (summary.contains("top_down_bands")) {
    if (auto chart = BandChart(summary["top_down_bands"], "groundmap_bands",
                               "The map from above by distance from the path", "cells")) {
      s.charts.push_back(std::move(*chart));
    }
  }
  const fs::path dir = project.layout().GroundMapDir();
  for (const auto& [name, caption] :
       {std::pair<const char*, const char*>{groundmap_files::kMapImage,
                                            "The map, one colour per class."},
        {groundmap_files::kTopDownTruth,
         "The synthetic world's labels seen from above, on the map's grid."}}) {
    if (!options.pictures || !fs::exists(dir / name)) continue;
    const std::string copy = std::string("groundmap_") + name;
    WriteImage(out_dir / copy, ReadImage(dir / name));  // atomically, and a broken PNG is named
    s.pictures.push_back({copy, caption});
  }
  s.shots.push_back({.file = "groundmap_view.png",
                     .view = "map",
                     .caption = "The map under the trajectory, as the viewer's overhead view."});
  s.legend = model.labels().classes();
  return s;
}

}  // namespace semap::ui::report
