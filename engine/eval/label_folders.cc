#include "eval/label_folders.h"

#include <optional>

#include "core/error.h"
#include "io/image_io.h"
#include "io/label_image.h"

namespace semap {
namespace fs = std::filesystem;

namespace {

std::string SizeText(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows);
}

}  // namespace

std::string DriveOfStem(const std::string& stem) { return stem.substr(0, stem.find('_')); }

LabelFolderScores EvaluateLabelFolders(const fs::path& gt_dir, const fs::path& pred_dir,
                                       const LabelSet& gt_labels, const LabelSet& pred_labels,
                                       bool allow_missing, bool by_drive, Progress& progress) {
  std::optional<LabelMapping> mapping;
  if (pred_labels.name() != gt_labels.name()) mapping = LabelMapping::Load(pred_labels, gt_labels);
  const std::vector<std::string> label_images = {".png", ".pgm", ".ppm"};
  const auto gt_files = FilesByStem(gt_dir, label_images);
  const auto pred_files = FilesByStem(pred_dir, label_images);
  LabelFolderScores scores{ConfusionMatrix(gt_labels), {}, {}, 0};
  for (const auto& [stem, path] : gt_files) {
    if (!pred_files.contains(stem)) scores.missing.push_back(stem);
  }
  const size_t pairs = gt_files.size() - scores.missing.size();
  if (!scores.missing.empty() && (!allow_missing || pairs == 0)) {
    std::string names;
    for (size_t i = 0; i < scores.missing.size() && i < 5; ++i) names += " " + scores.missing[i];
    throw Error(pred_dir, "has no prediction for " + std::to_string(scores.missing.size()) +
                              " of " + std::to_string(gt_files.size()) + " ground-truth frames (" +
                              names.substr(1) + (scores.missing.size() > 5 ? " ..." : "") + ")" +
                              (pairs > 0 ? "; --allow-missing scores the others" : ""));
  }
  progress.BeginStage("eval-labels", static_cast<int64_t>(pairs));
  for (const auto& [stem, gt_path] : gt_files) {
    const auto pred_it = pred_files.find(stem);
    if (pred_it == pred_files.end()) continue;
    const cv::Mat gt = ReadLabelImage(gt_path, gt_labels);
    cv::Mat pred = ReadLabelImage(pred_it->second, pred_labels);
    if (mapping) pred = mapping->Apply(pred);
    if (pred.size() != gt.size()) {
      throw Error(pred_it->second, "is " + SizeText(pred) + " but its ground truth " +
                                       gt_path.string() + " is " + SizeText(gt));
    }
    scores.matrix.Add(gt, pred, stem);
    if (by_drive) {
      scores.drives.try_emplace(DriveOfStem(stem), gt_labels).first->second.Add(gt, pred, stem);
    }
    progress.Advance();
  }
  progress.EndStage();
  scores.unmatched = pred_files.size() - pairs;
  return scores;
}

}  // namespace semap
