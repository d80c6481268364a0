#include "pipeline/labels_stage.h"

#include "pipeline/check_stage.h"

namespace semap {

StageRecord LabelsStage::Run(StageContext& context) {
  const SegmentationModel model = SegmentationModel::Load(model_);
  LabelSequenceOptions options = options_;
  const std::vector<int> bad = BadFrames(context.project);
  options.skip.insert(options.skip.end(), bad.begin(), bad.end());
  if (model.uses_depth()) {
    options.gt_depth = gt_depth_;
    if (!gt_depth_) options.depth_dir = context.project.layout().DepthDir();
  }
  const LabelSequenceSummary s = LabelSequence(context.dataset, model, options,
                                               context.project.StageDir(name()), context.progress);
  StageRecord record;
  for (const std::string& file : s.outputs) record.outputs.push_back(name() + "/" + file);
  record.summary = {{"model", model_.string()},
                    {"crf", CrfModeName(options.crf)},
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
