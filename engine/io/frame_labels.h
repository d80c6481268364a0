#pragma once
// Per-frame labellings of a dataset in the layout the pipeline's "labels" stage writes under
// PROJECT/labels (and `semap label` under its --out): index/%06d.png (uint8 class index),
// color/%06d.png (palette colours) and scores/%06d.npz (per-pixel class probabilities,
// io/class_scores.h). The labelled mesh, ground map and octree read frame labels through here,
// from such a folder or from the dataset's ground truth.

#include <filesystem>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/label_set.h"
#include "io/class_scores.h"
#include "io/dataset.h"

namespace semap {

/// "%06d": the file stem of a dataset frame's labels.
std::string FrameStem(int frame);
/// <labels_dir>/index/<stem>.png, color/<stem>.png, scores/<stem>.npz; a frame's stem is
/// FrameStem(frame), a plain image folder's the image's own.
std::filesystem::path LabelIndexPath(const std::filesystem::path& labels_dir,
                                     const std::string& stem);
std::filesystem::path LabelColorPath(const std::filesystem::path& labels_dir,
                                     const std::string& stem);
std::filesystem::path ClassScoresPath(const std::filesystem::path& labels_dir,
                                      const std::string& stem);
/// <labels_dir>/index, color and scores.
std::filesystem::path LabelIndexDir(const std::filesystem::path& labels_dir);
std::filesystem::path LabelColorDir(const std::filesystem::path& labels_dir);
std::filesystem::path ClassScoresDir(const std::filesystem::path& labels_dir);

/// Where the per-frame labels come from.
struct FrameLabelSource {
  /// The dataset's ground-truth labels (one-hot scores) instead of a labels folder.
  bool ground_truth = false;
  /// A labels folder holding index/ and/or scores/. With scores only, the labels are their
  /// argmax; with index images only, the scores are one-hot.
  std::filesystem::path dir;
  /// Hand labels (a project's annotations): `dir` holds the index images <stem>.png directly,
  /// and only the frames someone labelled have one.
  bool annotations = false;
  std::string Describe() const;
  /// The frames of `frames` that have labels: all of them, except for hand labels (the frames
  /// without a file are left out).
  std::vector<int> Available(const std::vector<int>& frames) const;
};

/// True when `labels_dir` holds a labelling (index/ or scores/).
bool HasFrameLabels(const std::filesystem::path& labels_dir);
/// True when the project's labels stage folder holds a labelling.
bool HasProjectLabels(const std::filesystem::path& project);

/// Resolves a labels option: "gt" (the dataset's ground truth), "project" (PROJECT/labels, the
/// labels stage), "annotations" (the project's hand labels, `semap annotate`), "auto" (the
/// project's labels when HasProjectLabels, else the ground truth when the dataset has some) or
/// a labels folder. Throws semap::Error when the source does not exist.
FrameLabelSource ResolveLabelSource(const std::string& spec, const std::filesystem::path& project,
                                    const Dataset& dataset);

/// The folder of index images of a project's label source, for tools that pair label images
/// by stem: "annotations" (hand labels), "labels" (the labels stage), "recursive", "gt" (the
/// dataset's ground truth, when it keeps them in one folder); anything else is a folder itself.
/// Throws semap::Error when the source has no such folder.
std::filesystem::path LabelImageFolder(const std::string& spec,
                                       const std::filesystem::path& project,
                                       const Dataset* dataset);

struct FrameLabels {
  cv::Mat labels;                     ///< CV_8UC1
  std::optional<ClassScores> scores;  ///< absent: one-hot of labels
  std::string source;                 ///< file (or frame) named in errors
};

/// Reads frame `frame`'s labels (scores only when `with_scores` and the folder has them). Throws
/// semap::Error naming the file when it is missing or malformed, or when its size or label count
/// does not fit the dataset and `labels`.
FrameLabels LoadFrameLabels(const Dataset& dataset, const FrameLabelSource& source, int frame,
                            const LabelSet& labels, bool with_scores = true);

}  // namespace semap
