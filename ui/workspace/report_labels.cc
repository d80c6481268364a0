// The report's sections of the labelling stages: the image labels, the recursive labeller and
// the hand labels.

#include <algorithm>
#include <opencv2/core.hpp>
#include <tuple>

#include "core/error.h"
#include "edit/annotation_store.h"
#include "io/frame_labels.h"
#include "io/image_io.h"
#include "io/json_fields.h"
#include "ui/workspace/report_sections.h"

namespace semap::ui::report {
namespace fs = std::filesystem;

namespace {

double Number(const nlohmann::json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : 0.0;
}

// Per-class `key` (a rate in [0, 1]) of an evaluation (eval/label_metrics.h ToJson), in percent,
// in the order of `classes`; classes without ground truth give 0.
Series PerClass(const nlohmann::json& evaluation, const std::vector<std::string>& classes,
                const char* key, const std::string& name, const Rgb& color) {
  Series s{.name = name, .color = color, .style = Series::Style::kBars};
  const nlohmann::json& per_class = evaluation.at("per_class");
  for (const std::string& c : classes) {
    s.y.push_back(per_class.contains(c) ? 100 * Number(per_class[c], key) : 0.0);
  }
  return s;
}

// The confusion matrix of an evaluation with each row divided by its ground-truth pixels, so
// the diagonal is the recall; the "unlabelled" column is left out of the picture.
Chart ConfusionHeatMap(const nlohmann::json& evaluation, const std::string& which) {
  Chart chart{.id = "confusion",
              .title = "Confusion, " + which + " (rows: truth, share of its pixels)",
              .x_label = "predicted class",
              .y_label = "true class",
              .kind = Chart::Kind::kHeatMap};
  chart.categories = evaluation.at("classes").get<std::vector<std::string>>();
  const auto& counts = evaluation.at("matrix").at("counts");
  const size_t k = chart.categories.size();
  if (counts.size() != k) throw Error("labels evaluation: the matrix is not one row per class");
  for (const auto& row : counts) {
    double total = 0;
    for (const auto& c : row) total += c.get<double>();
    for (size_t c = 0; c < k; ++c) {
      chart.cells.push_back(total > 0 ? row.at(c).get<double>() / total : 0.0);
    }
  }
  return chart;
}

}  // namespace

Section LabelsSection(const SceneModel& model, const Project& project,
                      const ReportOptions& options) {
  const StageRecord& record = *project.FindStage(stage_names::kLabels);
  Section s;
  AddFacts(s, record.summary,
           {{"unary_global_pct", "pixels right, classifier alone", 1, "%"},
            {"global_pct", "pixels right, after the CRF", 1, "%"},
            {"class_average_pct", "class-average recall", 1, "%"},
            {"mean_iou_pct", "mean IoU", 1, "%"},
            {"classify_ms_per_frame", "classifier per frame", 0, "ms"},
            {"crf_ms_per_frame", "CRF per frame", 0, "ms"},
            {"crf", "CRF", 0, ""}});
  const fs::path file = project.layout().LabelsDir() / project_files::kEvaluation;
  if (fs::exists(file)) {
    const nlohmann::json evaluation = json::ReadFile(file);
    // The labels stage writes both keys; with the CRF off they are the same labelling.
    const bool crf = evaluation.contains("crf") && record.summary.value("crf", "") != "none";
    const nlohmann::json& last = evaluation.at(crf ? "crf" : "unary");
    s.charts.push_back(ConfusionHeatMap(last, crf ? "after the CRF" : "classifier"));
    const auto classes = last.at("classes").get<std::vector<std::string>>();
    std::vector<Rgb> colors;  // of `classes`, from the label set (grey for an unknown name)
    const LabelSet& set = model.labels();
    for (const std::string& c : classes) {
      const std::optional<uint8_t> id = set.IdOf(c);
      colors.push_back(id ? set.at(*id).color : kTruthColor);
    }
    for (const auto& [key, id, title] :
         {std::tuple<const char*, const char*, const char*>{"recall", "class_recall", "Recall"},
          {"iou", "class_iou", "Intersection over union"}}) {
      Chart chart{.id = id,
                  .title = std::string(title) + " per class",
                  .x_label = "class",
                  .y_label = std::string(key == std::string("iou") ? "IoU" : "recall") + " (%)",
                  .kind = Chart::Kind::kCategories,
                  .categories = classes};
      // The classifier in grey, the CRF in the label set's class colours.
      if (evaluation.contains("unary")) {
        chart.series.push_back(
            PerClass(evaluation["unary"], classes, key, "classifier", kLightColor));
      }
      if (crf) {
        Series after = PerClass(evaluation["crf"], classes, key, "CRF", kTruthColor);
        after.name = "CRF (class colours)";
        after.bar_colors = colors;
        chart.series.push_back(std::move(after));
      }
      s.charts.push_back(std::move(chart));
    }
  }
  // The frame asked for (else the middle one) first, then frames spread through the drive.
  const int frames = model.num_frames();
  std::vector<int> shown;
  if (frames > 0) shown.push_back(std::clamp(options.frame.value_or(frames / 2), 0, frames - 1));
  for (int k = 0; frames > 0 && static_cast<int>(shown.size()) < options.label_frames &&
                  k < options.label_frames;
       ++k) {
    const auto frame =
        static_cast<int>((k + 1) * static_cast<int64_t>(frames) / (options.label_frames + 1));
    if (std::find(shown.begin(), shown.end(), frame) == shown.end()) shown.push_back(frame);
  }
  for (const int frame : shown) {
    s.shots.push_back({.file = "labels_" + std::to_string(frame) + ".png",
                       .view = "image",
                       .frame = frame,
                       .overlay = "labels",
                       .source = "pred",
                       .side_by_side = true,
                       .caption = "Frame " + std::to_string(frame) +
                                  ": ground truth, prediction, and the error (green right, red "
                                  "wrong)."});
  }
  s.legend = model.labels().classes();
  return s;
}

Section RecursiveSection(const Project& project) {
  const nlohmann::json& summary = project.FindStage(stage_names::kRecursive)->summary;
  Section s;
  AddFacts(s, summary,
           {{"single_frame_global_pct", "pixels right, each frame alone", 1, "%"},
            {"global_pct", "pixels right, recursive", 1, "%"},
            {"average_pct", "class-average recall, recursive", 1, "%"},
            {"total_ms_per_frame", "time per frame", 1, "ms"},
            {"fallbacks", "frames labelled alone (odometry lost)", 0, ""}});
  if (!summary.contains("evaluation")) return s;
  const nlohmann::json& e = summary["evaluation"];
  if (!e.contains("recursive") || !e["recursive"].contains("classes")) return s;
  Chart chart{.id = "recursive_f1",
              .title = "F1 per class",
              .x_label = "class",
              .y_label = "F1 (%)",
              .kind = Chart::Kind::kCategories};
  for (const auto& [name, unused] : e["recursive"]["classes"].items()) {
    chart.categories.push_back(name);
  }
  for (const auto& [key, name, color] :
       {std::tuple<const char*, const char*, Rgb>{"single", "each frame alone", kFirstColor},
        {"recursive", "recursive", kSecondColor}}) {
    if (!e.contains(key)) continue;
    Series series{.name = name, .color = color, .style = Series::Style::kBars};
    for (const std::string& c : chart.categories) {
      const nlohmann::json& classes = e[key].contains("classes") ? e[key]["classes"] : e[key];
      series.y.push_back(classes.contains(c) ? Number(classes[c], "f1_pct") : 0.0);
    }
    chart.series.push_back(std::move(series));
  }
  s.charts.push_back(std::move(chart));
  return s;
}

Section AnnotationSection(const SceneModel& model, const Project& project) {
  Section s;
  const AnnotationStore store(project.layout(), model.labels());
  const std::map<std::string, FrameStatus> status = store.ReadStatus();
  int done = 0, in_progress = 0;
  for (const auto& [stem, state] : status) {
    done += state == FrameStatus::kDone ? 1 : 0;
    in_progress += state == FrameStatus::kInProgress ? 1 : 0;
  }
  const int frames = model.num_frames();
  s.facts.emplace_back("frames done", std::to_string(done) + " of " + std::to_string(frames));
  s.facts.emplace_back("frames in progress", std::to_string(in_progress));
  // Agreement of each labelled frame with the labels stage's prediction, over its hand-labelled
  // pixels.
  Chart agreement{.id = "annotation_agreement",
                  .title = "Hand labels against the prediction",
                  .x_label = "frame",
                  .y_label = "pixels the prediction got right (%)",
                  .kind = Chart::Kind::kCategories};
  Series share{.name = "agreement", .color = kFirstColor, .style = Series::Style::kBars};
  const uint8_t void_id = model.labels().void_id();
  int64_t agree_total = 0, labelled_total = 0;
  for (int frame = 0; frame < frames; ++frame) {
    const std::string stem = model.FrameStem(frame);
    const fs::path predicted = LabelIndexPath(project.layout().LabelsDir(), stem);
    if (!fs::exists(predicted)) continue;
    const std::optional<FrameAnnotation> hand = store.Read(stem);
    if (!hand) continue;
    const cv::Mat labelled = hand->labels != void_id;
    const int pixels = cv::countNonZero(labelled);
    if (pixels == 0) continue;
    const cv::Mat prediction = ReadImage(predicted);
    if (prediction.size() != hand->labels.size()) {
      throw Error(predicted, "is not the size of the frame's hand labels");
    }
    const int agree = cv::countNonZero(labelled & (prediction == hand->labels));
    agreement.categories.push_back(stem);
    share.y.push_back(100.0 * agree / pixels);
    agree_total += agree;
    labelled_total += pixels;
  }
  if (labelled_total > 0) {
    s.facts.emplace_back("agreement with the prediction",
                         Fixed(100.0 * agree_total / labelled_total, 1,
                               "% of the hand-labelled "
                               "pixels"));
    agreement.series.push_back(std::move(share));
    s.charts.push_back(std::move(agreement));
  } else {
    s.note = "No hand-labelled frame has a prediction of the labels stage to compare with.";
  }
  return s;
}

}  // namespace semap::ui::report
