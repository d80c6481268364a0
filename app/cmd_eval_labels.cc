#include <cstdio>
#include <filesystem>
#include <map>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "commands.h"
#include "core/error.h"
#include "core/label_set.h"
#include "eval/label_metrics.h"
#include "io/atomic_file.h"
#include "io/image_io.h"
#include "io/label_image.h"
#include "terminal_progress.h"

namespace semap::app {
namespace {

namespace fs = std::filesystem;

/// Label images of `dir` by file stem, sorted; hidden files (e.g. partial outputs) are skipped.
std::map<std::string, fs::path> LabelImagesByStem(const fs::path& dir) {
  std::map<std::string, fs::path> out;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const fs::path& p = entry.path();
    const std::string ext = p.extension().string();
    if (!entry.is_regular_file() || p.filename().string().starts_with(".") ||
        (ext != ".png" && ext != ".pgm" && ext != ".ppm")) {
      continue;
    }
    const auto [it, inserted] = out.emplace(p.stem().string(), p);
    if (!inserted) {
      throw Error(p, "has the same file stem as " + it->second.filename().string() +
                         "; frames are paired by stem, so keep one");
    }
  }
  if (out.empty()) throw Error(dir, "holds no label images (.png, .pgm or .ppm)");
  return out;
}

/// An index image (one channel: class ids) or a colour image of the set's palette (3 or 4
/// channels), told apart by the channel count.
cv::Mat ReadLabels(const fs::path& path, const LabelSet& labels) {
  cv::Mat image = ReadImage(path, ImageMode::kUnchanged);
  // Decoding again costs ~1 ms but reuses the reader that checks every id against the set.
  if (image.channels() == 1) return ReadLabelIndexImage(path, labels);
  if (image.type() == CV_8UC4) {
    cv::Mat bgr(image.size(), CV_8UC3);
    const int from_to[] = {0, 0, 1, 1, 2, 2};
    cv::mixChannels(&image, 1, &bgr, 1, from_to, 3);
    image = bgr;
  }
  return LabelsFromColors(image, labels, UnknownColor::kError, path);
}

std::string SizeText(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows);
}

}  // namespace

void AddEvalLabelsCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "eval-labels",
      "Accuracy of predicted label images against ground truth, paired by file stem: pooled "
      "confusion matrix, per-class recall/precision/IoU, global accuracy, class-average recall "
      "and mean IoU (void ground truth ignored)");
  struct Args {
    std::string gt, pred, labelset, pred_labelset, out;
    bool allow_missing = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("--gt", args->gt,
                  "folder of ground-truth label images: index PNGs (8-bit class ids) or colour "
                  "PNGs of the label set's palette")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--pred", args->pred, "folder of predicted label images (index or colour)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--labelset", args->labelset, "label set of the ground truth, e.g. camvid11")
      ->required();
  cmd->add_option("--pred-labelset", args->pred_labelset,
                  "label set of the predictions when it differs; mapped to the ground truth's "
                  "through resources/labels/mappings");
  cmd->add_option("--out", args->out, "write the figures and the confusion matrix as JSON");
  cmd->add_flag("--allow-missing", args->allow_missing,
                "score the frames that have a prediction instead of failing on the others");
  cmd->callback([args] {
    const LabelSet gt_set = LabelSet::Load(args->labelset);
    const LabelSet pred_set =
        args->pred_labelset.empty() ? gt_set : LabelSet::Load(args->pred_labelset);
    std::optional<LabelMapping> mapping;
    if (pred_set.name() != gt_set.name()) mapping = LabelMapping::Load(pred_set, gt_set);

    const auto gt_files = LabelImagesByStem(args->gt);
    const auto pred_files = LabelImagesByStem(args->pred);
    std::vector<std::string> missing;
    for (const auto& [stem, path] : gt_files) {
      if (!pred_files.contains(stem)) missing.push_back(stem);
    }
    const size_t pairs = gt_files.size() - missing.size();
    if (!missing.empty() && (!args->allow_missing || pairs == 0)) {
      std::string names;
      for (size_t i = 0; i < missing.size() && i < 5; ++i) names += " " + missing[i];
      throw Error(args->pred, "has no prediction for " + std::to_string(missing.size()) + " of " +
                                  std::to_string(gt_files.size()) + " ground-truth frames (" +
                                  names.substr(1) + (missing.size() > 5 ? " ..." : "") + ")" +
                                  (pairs > 0 ? "; --allow-missing scores the others" : ""));
    }

    ConfusionMatrix matrix(gt_set);
    TerminalProgress progress;
    progress.BeginStage("eval-labels", static_cast<int64_t>(pairs));
    for (const auto& [stem, gt_path] : gt_files) {
      const auto pred_it = pred_files.find(stem);
      if (pred_it == pred_files.end()) continue;
      const cv::Mat gt = ReadLabels(gt_path, gt_set);
      cv::Mat pred = ReadLabels(pred_it->second, pred_set);
      if (mapping) pred = mapping->Apply(pred);
      if (pred.size() != gt.size()) {
        throw Error(pred_it->second, "is " + SizeText(pred) + " but its ground truth " +
                                         gt_path.string() + " is " + SizeText(gt));
      }
      matrix.Add(gt, pred, stem);
      progress.Advance();
    }
    progress.EndStage();

    std::printf("%s", matrix.ToTable().c_str());
    const size_t unmatched = pred_files.size() - pairs;
    if (!missing.empty()) {
      std::printf("%zu ground-truth frames without a prediction were skipped\n", missing.size());
    }
    if (unmatched > 0)
      std::printf("%zu predictions without ground truth were ignored\n", unmatched);
    if (!args->out.empty()) {
      nlohmann::json j = matrix.ToJson();
      j["gt_dir"] = args->gt;
      j["pred_dir"] = args->pred;
      j["pred_label_set"] = pred_set.name();
      j["missing_predictions"] = missing;
      j["unmatched_predictions"] = unmatched;
      WriteTextFileAtomically(args->out, j.dump(2) + "\n");
      std::printf("wrote %s\n", args->out.c_str());
    }
  });
}

}  // namespace semap::app
