#pragma once
// Where labelled images come from: a folder of images with a folder of label PNGs of the same
// names (CamVid's train/trainannot), or a Semap dataset with ground-truth labels (and depth for
// the 3D cues).

#include <filesystem>
#include <optional>
#include <vector>

#include "core/label_set.h"
#include "io/dataset.h"
#include "io/frame_labels.h"
#include "segmentation/segmentation_model.h"

namespace semap {

/// Images of `image_dir`, each paired with the label PNG of the same stem in `label_dir` (index
/// or palette colours, io/label_image.h ReadLabelImage). Throws semap::Error naming the image
/// when its label file is missing, unless `labelled_only` (hand labels of some frames): then
/// the images without one are left out, and it is an error only when none has one. Sizes are
/// checked when an image is loaded.
TrainingSet TrainingSetFromFolders(const std::filesystem::path& image_dir,
                                   const std::filesystem::path& label_dir, const LabelSet& labels,
                                   bool labelled_only = false);

struct DatasetTrainingOptions {
  bool use_depth = false;  ///< 3D cues from the ground-truth depth
  double camera_height_m = 1.65;
  int first_frame = 0, end_frame = -1;  ///< half-open range; -1 = to the last frame
  int frame_step = 1;
  /// Train on these frame labels (e.g. a project's hand labels: ResolveLabelSource
  /// "annotations") instead of the ground truth; frames without are left out.
  std::optional<FrameLabelSource> labels;
};

/// Frames of `dataset` with their ground-truth labels, mapped into `labels` through
/// resources/labels/mappings when the dataset uses another label set. Throws semap::Error
/// naming the dataset when it has no ground-truth labels (or no depth but use_depth), or when
/// no mapping from its label set to `labels` exists. `dataset` must outlive the set.
TrainingSet TrainingSetFromDataset(const Dataset& dataset, const LabelSet& labels,
                                   const DatasetTrainingOptions& options);

}  // namespace semap
