#include "pipeline/labels_stage.h"

#include <cmath>
#include <optional>

#include "eval/label_metrics.h"
#include "io/frame_labels.h"
#include "io/json_fields.h"
#include "pipeline/check_stage.h"
#include "pipeline/segments.h"

namespace semap {

StageRecord LabelsStage::Run(StageContext& context) {
  const SegmentationModel model = SegmentationModel::Load(model_);
  LabelSequenceOptions options = options_;
  const std::vector<int> left_out = FramesLeftOut(context);
  options.skip.insert(options.skip.end(), left_out.begin(), left_out.end());
  if (model.uses_depth()) {
    options.gt_depth = gt_depth_;
    if (!gt_depth_) options.depth_dir = context.project.layout().DepthDir();
  }
  const LabelSequenceSummary s = LabelSequence(context.dataset, model, options,
                                               context.project.StageDir(name()), context.progress);
  return Record(s);
}

StageRecord LabelsStage::Merge(StageContext& context) {
  const std::filesystem::path dir = context.project.StageDir(name());
  LabelSequenceSummary s;
  for (const std::string& file : CopyCoreFrameFiles(*context.segments, name(), dir)) {
    s.frames += std::filesystem::path(file).parent_path() == "index";
  }
  s.outputs = {"index", "color", "scores"};
  const auto mean = [&](const char* key) {
    return std::round(10 * FrameWeightedMean(*context.segments, name(), std::string("/") + key)) /
           10;
  };
  s.classify_ms_per_frame = mean("classify_ms_per_frame");
  s.crf_ms_per_frame = mean("crf_ms_per_frame");
  // The segments scored their own frames only (FramesLeftOut), so the matrices add up to the
  // drive's exactly.
  std::optional<ConfusionMatrix> unary, crf;
  for (const SegmentProject& segment : *context.segments) {
    const std::filesystem::path file =
        segment.project.layout().LabelsDir() / project_files::kEvaluation;
    if (!std::filesystem::exists(file)) {
      unary.reset();
      break;
    }
    const nlohmann::json j = json::ReadFile(file);
    const auto rename = [&](const std::string& stem) { return segment.segment.GlobalStem(stem); };
    const LabelSet labels = LabelSet::Load(j.at("crf").at("label_set").get<std::string>());
    const ConfusionMatrix u = ConfusionMatrix::FromJson(j.at("unary"), labels, file, rename);
    const ConfusionMatrix c = ConfusionMatrix::FromJson(j.at("crf"), labels, file, rename);
    if (!unary) {
      unary.emplace(u);
      crf.emplace(c);
    } else {
      unary->Merge(u);
      crf->Merge(c);
    }
  }
  if (unary) WriteLabelEvaluation(*unary, *crf, dir, s);
  StageRecord record = Record(s);
  record.summary["merged_segments"] = context.segments->size();
  return record;
}

StageRecord LabelsStage::Record(const LabelSequenceSummary& s) const {
  StageRecord record;
  for (const std::string& file : s.outputs) record.outputs.push_back(name() + "/" + file);
  record.summary = {{"model", model_.string()},
                    {"crf", CrfModeName(options_.crf)},
                    {"frames", s.frames},
                    {"classify_ms_per_frame", s.classify_ms_per_frame},
                    {"crf_ms_per_frame", s.crf_ms_per_frame}};
  if (!s.scores.is_null()) {
    record.summary["unary_global_pct"] = s.scores["unary"]["global_pct"];
    record.summary["global_pct"] = s.scores["crf"]["global_pct"];
    record.summary["class_average_pct"] = s.scores["crf"]["class_average_pct"];
    record.summary["mean_iou_pct"] = s.scores["crf"]["mean_iou_pct"];
  }
  return record;
}

}  // namespace semap
