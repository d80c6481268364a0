#pragma once
// Semantic-label accuracy against ground truth: a confusion matrix pooled over many frames and
// the usual scores derived from it. Every stage that predicts labels (image CRF, mesh
// reprojection, ground map, octree) is evaluated through this one class so that numbers are
// comparable between stages.

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/label_set.h"

namespace semap {

/// Scores of one class. Rates are fractions in [0, 1]; nullopt where they are 0/0.
struct ClassLabelMetrics {
  std::string name;
  int64_t gt_pixels = 0;         ///< tp + fn
  int64_t predicted_pixels = 0;  ///< tp + fp
  int64_t true_positives = 0;
  std::optional<double> recall;     ///< tp / (tp + fn); nullopt without ground-truth pixels
  std::optional<double> precision;  ///< tp / (tp + fp); nullopt when never predicted
  std::optional<double> iou;        ///< tp / (tp + fn + fp); nullopt when absent from both
};

/// Pooled scores. Classes absent from both ground truth and prediction take no part in any mean.
/// Class-average recall averages the classes that have ground-truth pixels (recall is undefined
/// for the others); mean IoU averages the classes present in ground truth or prediction, so a
/// class that is predicted but never true contributes its IoU of 0.
struct LabelMetricsSummary {
  int64_t pixels = 0;          ///< evaluated pixels: ground truth not void
  int64_t unlabelled = 0;      ///< of those, predicted void or an id outside the label set
  double global_accuracy = 0;  ///< correct / pixels
  double class_average_recall = 0;
  double mean_iou = 0;
  int recall_classes = 0;  ///< classes averaged into class_average_recall
  int iou_classes = 0;     ///< classes averaged into mean_iou
  int frames = 0;
};

/// Confusion matrix over a label set's classes: rows are ground truth, columns the prediction,
/// plus one last column "unlabelled" for predictions that are void or not a class of the set
/// (they count as misses of the true class but as nobody's false positive). Ground-truth pixels
/// with the set's void id are skipped. Pooled: counts add up over frames, so large frames and
/// frequent classes weigh more, as in the CamVid/KITTI benchmarks.
class ConfusionMatrix {
 public:
  explicit ConfusionMatrix(const LabelSet& labels);

  /// Accumulates one frame. `gt` and `pred` are single-channel label index images, CV_8U, CV_16U
  /// or CV_32S (types may differ). Throws semap::Error naming `frame` when the sizes or formats
  /// differ or a ground-truth pixel is neither a class nor the void id. `frame` is recorded in
  /// frames().
  void Add(const cv::Mat& gt, const cv::Mat& pred, const std::string& frame);
  /// Adds another matrix of the same label set (e.g. from another thread).
  void Merge(const ConfusionMatrix& other);

  int num_classes() const { return num_classes_; }
  /// Pixels of true class `gt` predicted as `pred`; pred == num_classes() is "unlabelled".
  int64_t count(int gt, int pred) const { return counts_[gt * (num_classes_ + 1) + pred]; }
  const std::vector<std::string>& frames() const { return frames_; }

  std::vector<ClassLabelMetrics> PerClass() const;
  LabelMetricsSummary Summary() const;

  /// {"label_set", "void_id", "classes", "matrix": {"rows", "columns", "counts"}, "per_class":
  /// {name: {...}}, "summary": {...}, "frames": [...]}; undefined rates are null.
  nlohmann::json ToJson() const;
  /// A matrix ToJson wrote, of `labels`' classes, its frames renamed by `rename` (e.g. into
  /// another numbering). Throws semap::Error naming `file` when it is of another label set or
  /// its counts are not a matrix of the classes.
  static ConfusionMatrix FromJson(const nlohmann::json& j, const LabelSet& labels,
                                  const std::string& file,
                                  const std::function<std::string(const std::string&)>& rename);
  /// Fixed-width per-class table (gt pixels, recall, precision, IoU in %) and a summary line.
  std::string ToTable() const;

 private:
  void AddIndexed(const cv::Mat& gt, const cv::Mat& pred, const std::string& frame);
  void AddBytes(const cv::Mat& gt, const cv::Mat& pred, const std::string& frame);
  [[noreturn]] void ThrowBadTruth(const cv::Mat& gt, int id, const std::string& frame) const;

  std::string label_set_;
  std::vector<std::string> class_names_;
  int num_classes_ = 0;
  int void_id_ = -1;             ///< -1 when the set has no void label
  std::vector<int64_t> counts_;  ///< num_classes_ x (num_classes_ + 1), row-major
  std::vector<std::string> frames_;
};

/// One line per named matrix (of one label set): frames, global accuracy, class-average recall,
/// mean IoU and every class's recall, in %; for comparing drives, folds or labellings.
std::string SummaryTable(const std::vector<std::pair<std::string, const ConfusionMatrix*>>& rows);

}  // namespace semap
