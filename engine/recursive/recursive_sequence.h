#pragma once
// The recursive labeller over a dataset: training a model from frames with ground-truth labels
// (mapped to the model's label set, object4 by default), and labelling a sequence with per-frame
// outputs, timings and, where ground truth exists, single-frame against recursive scores.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/progress.h"
#include "eval/label_metrics.h"
#include "io/dataset.h"
#include "recursive/recursive_labeller.h"

namespace semap {

/// Where the depth maps come from: a folder of %06d.pfm (the depth stage) or, when empty, the
/// dataset's ground-truth depth.
struct RecursiveDepthSource {
  std::optional<std::filesystem::path> dir;
};

struct RecursiveTrainOptions {
  RecursiveOptions labeller;
  FeatureSet feature_set = FeatureSet::kAll;
  int k = 10;
  int first_frame = 0, end_frame = -1, step = 1;
  /// A superpixel becomes a training sample when this fraction of its pixels share one class.
  double min_purity = 0.6;
  /// Grid-search the two Potts weights (single-frame MAP accuracy on every other training frame,
  /// k-NN fitted on the rest); otherwise keep labeller-independent defaults.
  bool tune_pairwise = true;
  void Check() const;
};

/// Trains on the frames with ground-truth labels. Throws semap::Error when the dataset has no
/// ground-truth labels, no mapping to object4 exists, or no sample is found.
RecursiveModel TrainRecursiveModel(const Dataset& dataset, const RecursiveDepthSource& depth,
                                   const RecursiveTrainOptions& options, nlohmann::json& report,
                                   Progress& progress);

struct RecursiveRunOptions {
  RecursiveOptions labeller;
  int first_frame = 0, end_frame = -1;
  bool write_marginals = true;  ///< scores/%06d.npz (uint8 marginals) beside index/
  /// Also infer every frame alone on the same superpixels and score both (needs ground truth).
  bool compare_single = true;
  /// Frames scored against the ground truth, [first, end) (a segment's own frames); the
  /// others are labelled (the recursion's history) but not scored.
  std::pair<int, int> scored = {0, INT32_MAX};
};

struct RecursiveRunSummary {
  int frames = 0;
  /// Scored frames labelled alone after the first (lost pose or jump; not a drive's first frame).
  int fallbacks = 0;
  double mean_nodes = 0;
  RecursiveTimings mean_ms;
  nlohmann::json evaluation;  ///< {"coverage", "single", "recursive"} when there is ground truth
  std::vector<std::string> outputs;
  nlohmann::json ToJson() const;
};

/// Labels frames [first, end) into out_dir in the layout of io/frame_labels.h: index/%06d.png
/// (the model's label set), color/%06d.png, scores/%06d.npz (the marginals), and
/// out_dir/summary.json. `poses` has one world_from_cam per
/// dataset frame (empty: no recursion); frames in `lost` are odometry failures.
RecursiveRunSummary RunRecursiveLabelling(const Dataset& dataset, const RecursiveModel& model,
                                          const RecursiveDepthSource& depth,
                                          const std::vector<Pose>& poses, const std::set<int>& lost,
                                          const RecursiveRunOptions& options,
                                          const std::filesystem::path& out_dir, Progress& progress);

/// The evaluation's pixel counts: <out_dir>/evaluation.json, which RunRecursiveLabelling writes
/// when it scores, so that segments' evaluations add up (RecursiveEvaluation::Merge).
struct RecursiveEvaluation {
  std::optional<ConfusionMatrix> single, recursive;
  std::int64_t covered = 0, truth_pixels = 0;

  /// Adds another evaluation of the same label set.
  void Merge(const RecursiveEvaluation& other);
  /// RecursiveRunSummary::evaluation: {"coverage_pct", "recursive", "single"}; null when empty.
  nlohmann::json Scores() const;
  void Write(const std::filesystem::path& file) const;
  /// Throws semap::Error naming `file` when it is missing or malformed; frames renamed by
  /// `rename` (ConfusionMatrix::FromJson).
  static RecursiveEvaluation Read(const std::filesystem::path& file,
                                  const std::function<std::string(const std::string&)>& rename);
};

/// Recall, precision and F1 per class and global / class-average accuracy of a confusion
/// matrix, the figures of the paper's Tables 2 and 3.
nlohmann::json RecursiveScores(const ConfusionMatrix& matrix);

}  // namespace semap
