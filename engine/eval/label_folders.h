#pragma once
// Scoring a folder of predicted label images against a folder of ground truth, paired by file
// stem (`semap eval-labels`): any mix of index and palette-colour PNGs, predictions of another
// label set mapped through resources/labels/mappings.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/label_set.h"
#include "core/progress.h"
#include "eval/label_metrics.h"

namespace semap {

struct LabelFolderScores {
  ConfusionMatrix matrix;
  /// With `by_drive`: one matrix per drive, the stem's prefix before its first '_' (CamVid's
  /// `0016E5_07959` is drive 0016E5; a stem without '_' is its own drive).
  std::map<std::string, ConfusionMatrix> drives;
  std::vector<std::string> missing;  ///< ground-truth stems without a prediction
  size_t unmatched = 0;              ///< predictions without ground truth
};

/// Throws semap::Error naming the folder when predictions are missing (unless `allow_missing`
/// and at least one frame pairs), a file cannot be read or a prediction's size differs from its
/// ground truth's; semap::Cancelled on cancel.
LabelFolderScores EvaluateLabelFolders(const std::filesystem::path& gt_dir,
                                       const std::filesystem::path& pred_dir,
                                       const LabelSet& gt_labels, const LabelSet& pred_labels,
                                       bool allow_missing, bool by_drive, Progress& progress);

/// The drive of a frame stem: its prefix before the first '_', or the whole stem.
std::string DriveOfStem(const std::string& stem);

}  // namespace semap
