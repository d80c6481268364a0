#pragma once
// Labelling a whole dataset (the pipeline's "labels" stage and `semap label DATASET`): per frame
// the unary classifier's class scores, then the image CRF, written under the output folder in the
// layout of io/frame_labels.h (index/, color/, scores/ per frame) and, when the dataset has
// ground-truth labels, scored against them before and after the CRF.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/progress.h"
#include "io/class_scores.h"
#include "io/dataset.h"
#include "io/json_fields.h"
#include "segmentation/image_crf.h"
#include "segmentation/segmentation_model.h"

namespace semap {

class ConfusionMatrix;

struct LabelSequenceOptions {
  /// Classify every stride-th pixel and interpolate the probabilities (Classify).
  int stride = 2;
  /// A network unary's test-time augmentation (the forest ignores it).
  NetworkInference network;
  /// kNone: the unary argmax; kPotts: the pairwise CRF; kPn: pairwise + Robust P^N.
  enum class Crf { kNone, kPotts, kPn };
  Crf crf = Crf::kPn;
  /// Terms and solver of the CRF (its segmentations are used only by kPn).
  ImageCrfOptions image_crf;
  /// When image_crf.boundary_costs is empty: the class-weighted Potts costs of the model's
  /// training frequencies with this exponent (SegmentationModel::BoundaryCosts; 0 = plain
  /// Potts).
  double class_weighting = kDefaultClassWeighting;
  /// 3D cues for a model trained with them: depth maps <depth_dir>/%06d.pfm (metres, e.g. the
  /// depth stage's), or the dataset's ground-truth depth.
  std::optional<std::filesystem::path> depth_dir;
  bool gt_depth = false;
  double camera_height_m = 1.65;  ///< for the height cue
  ScoresEncoding scores_encoding = ScoresEncoding::kUint8;
  std::vector<int> skip;  ///< frames to leave out (no files are written for them)
  int first_frame = 0;
  int end_frame = -1;  ///< one past the last; -1 = to the end

  static constexpr json::Names kCrfNames{std::to_array<json::Named<Crf>>(
      {{Crf::kNone, "none"}, {Crf::kPotts, "potts"}, {Crf::kPn, "pn"}})};
  static constexpr json::Names kEncodingNames{std::to_array<json::Named<ScoresEncoding>>(
      {{ScoresEncoding::kUint8, "uint8"}, {ScoresEncoding::kFloat32, "float32"}})};

  /// Throws semap::Error explaining the first unusable option.
  void Check() const;
  /// The options (not the wiring: depth_dir, gt_depth, skip), for cache keys and reports.
  nlohmann::json ToJson() const { return json::Write(*this); }
  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("stride", self.stride);
    v("network", self.network);
    v("crf", self.crf, kCrfNames);
    v("image_crf", self.image_crf);
    v("class_weighting", self.class_weighting);
    v("camera_height_m", self.camera_height_m);
    v("scores_encoding", self.scores_encoding, kEncodingNames);
    v("first_frame", self.first_frame);
    v("end_frame", self.end_frame);
  }
};

/// "none" | "potts" | "pn"; throws semap::Error for anything else.
LabelSequenceOptions::Crf ParseCrfMode(const std::string& name);
const char* CrfModeName(LabelSequenceOptions::Crf mode);

/// One labelled image: the classifier's scores, their argmax and the CRF's labels.
struct ImageLabelling {
  ClassScores scores;
  cv::Mat unary;                     ///< CV_8UC1 argmax of scores
  cv::Mat labels;                    ///< CV_8UC1 after the CRF (= unary for Crf::kNone)
  double classify_s = 0, crf_s = 0;  ///< CPU time of the calling thread
  double energy_unary_argmin = 0, energy_crf = 0;
};

/// Classifies `bgr` (CV_8UC3) and runs the options' CRF; `depth` as for Classify.
ImageLabelling LabelImage(const SegmentationModel& model, const cv::Mat& bgr,
                          const DepthCues* depth, const LabelSequenceOptions& options);

/// Writes index/<stem>.png, color/<stem>.png and scores/<stem>.npz under `dir` (atomically).
void WriteImageLabelling(const std::filesystem::path& dir, const std::string& stem,
                         const ImageLabelling& labelling, const LabelSet& labels,
                         ScoresEncoding encoding);

struct LabelSequenceSummary {
  int frames = 0;
  int skipped = 0;
  /// CPU time per frame of one thread (frames run in parallel, one per thread).
  double classify_ms_per_frame = 0;
  double crf_ms_per_frame = 0;
  /// Mean energies of the CRF: its unary argmin start and its result.
  double energy_unary_argmin = 0;
  double energy_crf = 0;
  /// {"unary": ConfusionMatrix::ToJson, "crf": ...} against the ground truth; null without.
  nlohmann::json evaluation;
  /// {"unary"|"crf": {"global_pct", "class_average_pct", "mean_iou_pct"}}; null without.
  nlohmann::json scores;
  std::vector<std::string> outputs;  ///< relative to the output folder
  nlohmann::json ToJson() const;
};

/// Writes <out_dir>/evaluation.json of the classifier's and the CRF's confusion matrices and puts
/// them and their headline figures into `summary` (evaluation, scores, outputs).
void WriteLabelEvaluation(const ConfusionMatrix& unary, const ConfusionMatrix& crf,
                          const std::filesystem::path& out_dir, LabelSequenceSummary& summary);

/// Labels the frames of `dataset` with `model` into `out_dir` (index/, color/, scores/, and
/// evaluation.json when scored). Throws semap::Error for bad options, a model whose label set
/// differs from the dataset's ground truth, missing depth for a depth model, an unwritable
/// `out_dir`; semap::Cancelled on cancel. Frames run in parallel, one per thread.
LabelSequenceSummary LabelSequence(const Dataset& dataset, const SegmentationModel& model,
                                   const LabelSequenceOptions& options,
                                   const std::filesystem::path& out_dir, Progress& progress);

}  // namespace semap
