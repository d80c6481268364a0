#include "segmentation/label_sequence.h"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <set>

#include "core/error.h"
#include "core/parallel.h"
#include "eval/label_metrics.h"
#include "io/atomic_file.h"
#include "io/frame_labels.h"
#include "io/image_io.h"
#include "io/label_image.h"
#include "io/pfm.h"
#include "io/project.h"

namespace semap {
namespace fs = std::filesystem;

namespace {

// CPU time of the calling thread: frames run side by side, so wall time would count the other
// frames' work as this one's.
double ThreadSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

nlohmann::json Headline(const ConfusionMatrix& m) {
  const LabelMetricsSummary s = m.Summary();
  auto pct = [](double v) { return std::round(v * 1000) / 10; };
  return {{"global_pct", pct(s.global_accuracy)},
          {"class_average_pct", pct(s.class_average_recall)},
          {"mean_iou_pct", pct(s.mean_iou)}};
}

// Per-thread accumulators, merged after the loop.
struct Partial {
  std::unique_ptr<ConfusionMatrix> unary, crf;
  double classify_s = 0, crf_s = 0, energy_start = 0, energy_end = 0;
};

}  // namespace

LabelSequenceOptions::Crf ParseCrfMode(const std::string& name) {
  return LabelSequenceOptions::kCrfNames.Parse(name, "unknown CRF");
}

const char* CrfModeName(LabelSequenceOptions::Crf mode) {
  return LabelSequenceOptions::kCrfNames.Name(mode);
}

void LabelSequenceOptions::Check() const {
  if (stride < 1 || stride > 16) throw Error("labelling: the stride must be in [1, 16]");
  network.Check();
  if (depth_dir && gt_depth) throw Error("labelling: give a depth folder or ground-truth depth");
  if (!(camera_height_m > 0)) throw Error("labelling: the camera height must be > 0");
  CheckClassWeighting(class_weighting, "labelling");
  if (first_frame < 0 || (end_frame >= 0 && end_frame <= first_frame)) {
    throw Error("labelling: empty frame range");
  }
  if (crf == Crf::kPn && image_crf.segmentations.empty()) {
    throw Error("labelling: the P^N CRF needs at least one segmentation");
  }
  if (crf != Crf::kNone) image_crf.Check();
}

nlohmann::json LabelSequenceSummary::ToJson() const {
  nlohmann::json j = {{"frames", frames},
                      {"skipped", skipped},
                      {"classify_ms_per_frame", classify_ms_per_frame},
                      {"crf_ms_per_frame", crf_ms_per_frame},
                      {"outputs", outputs}};
  if (crf_ms_per_frame > 0) {
    j["energy_unary_argmin"] = energy_unary_argmin;
    j["energy_crf"] = energy_crf;
  }
  if (!scores.is_null()) j["scores"] = scores;
  return j;
}

ImageLabelling LabelImage(const SegmentationModel& model, const cv::Mat& bgr,
                          const DepthCues* depth, const LabelSequenceOptions& options) {
  ImageLabelling out;
  const double t0 = ThreadSeconds();
  out.scores = Classify(model, bgr, depth, options.stride, options.network);
  out.unary = ArgmaxLabels(out.scores);
  const double t1 = ThreadSeconds();
  out.classify_s = t1 - t0;
  out.labels = out.unary;
  if (options.crf != LabelSequenceOptions::Crf::kNone) {
    ImageCrfOptions crf = options.image_crf;
    if (options.crf == LabelSequenceOptions::Crf::kPotts) crf.segmentations.clear();
    if (crf.boundary_costs.empty())
      crf.boundary_costs = model.BoundaryCosts(options.class_weighting);
    const ImageCrfResult r = LabelImageCrf(out.scores, bgr, crf);
    out.labels = r.labels;
    out.energy_unary_argmin = r.expansion.initial_energy;
    out.energy_crf = r.expansion.final_energy;
    out.crf_s = ThreadSeconds() - t1;
  }
  return out;
}

void WriteImageLabelling(const fs::path& dir, const std::string& stem,
                         const ImageLabelling& labelling, const LabelSet& labels,
                         ScoresEncoding encoding) {
  WriteImage(LabelIndexPath(dir, stem), labelling.labels);
  WriteImage(LabelColorPath(dir, stem), ColorizeLabels(labelling.labels, labels));
  WriteClassScores(ClassScoresPath(dir, stem), labelling.scores, encoding);
}

void WriteLabelEvaluation(const ConfusionMatrix& unary, const ConfusionMatrix& crf,
                          const fs::path& out_dir, LabelSequenceSummary& summary) {
  summary.evaluation = {{"unary", unary.ToJson()}, {"crf", crf.ToJson()}};
  summary.scores = {{"unary", Headline(unary)}, {"crf", Headline(crf)}};
  WriteTextFileAtomically(out_dir / project_files::kEvaluation, summary.evaluation.dump(2));
  summary.outputs.push_back(project_files::kEvaluation);
}

LabelSequenceSummary LabelSequence(const Dataset& dataset, const SegmentationModel& model,
                                   const LabelSequenceOptions& options, const fs::path& out_dir,
                                   Progress& progress) {
  options.Check();
  const LabelSet labels = LabelSet::Load(model.label_set());
  if (dataset.gt_label_set() && *dataset.gt_label_set() != model.label_set()) {
    throw Error(dataset.root(), "ground truth uses label set '" + *dataset.gt_label_set() +
                                    "' but the model labels '" + model.label_set() +
                                    "'; train a model on '" + *dataset.gt_label_set() + "'");
  }
  const bool with_depth = model.uses_depth();
  if (with_depth && !options.depth_dir && !options.gt_depth) {
    throw Error("the model uses 3D cues: give depth maps or ground-truth depth");
  }
  if (with_depth && options.gt_depth && !dataset.has_gt_depth()) {
    throw Error(dataset.root(), "has no ground-truth depth for the model's 3D cues");
  }
  const bool evaluate = dataset.has_gt_labels();

  const int end =
      options.end_frame < 0 ? dataset.size() : std::min(options.end_frame, dataset.size());
  const std::set<int> skip(options.skip.begin(), options.skip.end());
  std::vector<int> frames;
  LabelSequenceSummary summary;
  for (int i = options.first_frame; i < end; ++i) {
    if (skip.count(i)) {
      ++summary.skipped;
    } else {
      frames.push_back(i);
    }
  }
  if (frames.empty()) throw Error(dataset.root(), "no frames to label");
  for (const fs::path& dir :
       {LabelIndexDir(out_dir), LabelColorDir(out_dir), ClassScoresDir(out_dir)}) {
    EnsureWritableDir(dir);
  }

  std::vector<Partial> per_thread(MaxParallelThreads());
  progress.BeginStage("labels", static_cast<int64_t>(frames.size()));
  ParallelFrames(frames, progress, [&](int i, int thread) {
    Partial& part = per_thread[thread];
    if (evaluate && !part.unary) {
      part.unary = std::make_unique<ConfusionMatrix>(labels);
      part.crf = std::make_unique<ConfusionMatrix>(labels);
    }
    const Frame frame = dataset.LoadFrame(
        i, {.left = true, .right = false, .ground_truth = evaluate || options.gt_depth});
    const cv::Mat& image = frame.left;
    if (image.type() != CV_8UC3) {
      throw Error(dataset.frames()[i].left, "is not a colour image; the classifier needs colour");
    }
    std::optional<DepthCues> depth;
    if (with_depth) {
      depth = DepthCues{.depth_m = options.gt_depth
                                       ? frame.gt_depth
                                       : ReadPfm(*options.depth_dir / (FrameStem(i) + ".pfm")),
                        .camera = dataset.rig().left,
                        .camera_height_m = options.camera_height_m};
    }
    const ImageLabelling l = LabelImage(model, image, depth ? &*depth : nullptr, options);
    part.classify_s += l.classify_s;
    part.crf_s += l.crf_s;
    part.energy_start += l.energy_unary_argmin;
    part.energy_end += l.energy_crf;
    WriteImageLabelling(out_dir, FrameStem(i), l, labels, options.scores_encoding);
    if (evaluate) {
      const std::string name = dataset.frames()[i].left.filename().string();
      part.unary->Add(frame.gt_labels, l.unary, name);
      part.crf->Add(frame.gt_labels, l.labels, name);
    }
  });
  progress.EndStage();

  ConfusionMatrix unary(labels), final_labels(labels);
  double classify_s = 0, crf_s = 0;
  for (const Partial& part : per_thread) {
    classify_s += part.classify_s;
    crf_s += part.crf_s;
    summary.energy_unary_argmin += part.energy_start;
    summary.energy_crf += part.energy_end;
    if (part.unary) {
      unary.Merge(*part.unary);
      final_labels.Merge(*part.crf);
    }
  }
  const double n = static_cast<double>(frames.size());
  summary.frames = static_cast<int>(frames.size());
  summary.classify_ms_per_frame = std::round(1e4 * classify_s / n) / 10;
  summary.crf_ms_per_frame = std::round(1e4 * crf_s / n) / 10;
  summary.energy_unary_argmin /= n;
  summary.energy_crf /= n;
  summary.outputs = {"index", "color", "scores"};
  if (evaluate) WriteLabelEvaluation(unary, final_labels, out_dir, summary);
  return summary;
}

}  // namespace semap
