#include "segmentation/training_set.h"

#include <algorithm>
#include <memory>

#include "core/error.h"
#include "io/image_io.h"
#include "io/label_image.h"

namespace semap {
namespace fs = std::filesystem;

TrainingSet TrainingSetFromFolders(const fs::path& image_dir, const fs::path& label_dir,
                                   const LabelSet& labels, bool labelled_only) {
  if (!fs::is_directory(label_dir)) throw Error(label_dir, "is not a folder");
  auto images = std::make_shared<std::vector<fs::path>>();
  auto label_files = std::make_shared<std::vector<fs::path>>();
  for (const fs::path& image : ListImageFiles(image_dir)) {
    fs::path label = label_dir / (image.stem().string() + ".png");
    if (!fs::exists(label)) {
      if (labelled_only) continue;
      throw Error(image, "has no label image " + label.string() + " (same name, .png)");
    }
    images->push_back(image);
    label_files->push_back(std::move(label));
  }
  if (images->empty()) throw Error(label_dir, "labels none of the images of " + image_dir.string());
  TrainingSet set;
  set.size = static_cast<int>(images->size());
  set.load = [images, label_files, labels](int i) {
    TrainingImage t;
    t.source = (*images)[i].string();
    t.image = ReadImage((*images)[i], ImageMode::kColor);
    t.labels = ReadLabelImage((*label_files)[i], labels);
    if (t.labels.size() != t.image.size()) {
      throw Error((*label_files)[i], "label image of " + std::to_string(t.labels.cols) + "x" +
                                         std::to_string(t.labels.rows) + " does not match the " +
                                         std::to_string(t.image.cols) + "x" +
                                         std::to_string(t.image.rows) + " image " + t.source);
    }
    return t;
  };
  return set;
}

TrainingSet TrainingSetFromDataset(const Dataset& dataset, const LabelSet& labels,
                                   const DatasetTrainingOptions& options) {
  if (!options.labels && (!dataset.has_gt_labels() || !dataset.gt_label_set())) {
    throw Error(dataset.root(), "has no ground-truth labels to train on");
  }
  if (options.use_depth && !dataset.has_gt_depth()) {
    throw Error(dataset.root(), "has no ground-truth depth for the 3D cues");
  }
  if (options.frame_step < 1) throw Error("frame step must be at least 1");
  std::optional<LabelMapping> mapping;
  if (!options.labels && *dataset.gt_label_set() != labels.name()) {
    const LabelSet from = LabelSet::Load(*dataset.gt_label_set());
    try {
      mapping = LabelMapping::Load(from, labels);
    } catch (const Error& e) {
      throw Error(dataset.root(), "ground truth is in label set '" + from.name() + "', not '" +
                                      labels.name() + "', and there is no mapping between them (" +
                                      e.what() + ")");
    }
  }
  const int end =
      options.end_frame < 0 ? dataset.size() : std::min(options.end_frame, dataset.size());
  auto frames = std::make_shared<std::vector<int>>();
  for (int i = std::max(options.first_frame, 0); i < end; i += options.frame_step) {
    frames->push_back(i);
  }
  if (options.labels) *frames = options.labels->Available(*frames);
  if (frames->empty()) {
    throw Error(dataset.root(), "the frame range selects no frames with labels");
  }
  TrainingSet set;
  set.size = static_cast<int>(frames->size());
  set.load = [&dataset, frames, mapping, options, labels](int i) {
    const int index = (*frames)[i];
    FrameParts parts;
    parts.right = false;
    parts.ground_truth = !options.labels || options.use_depth;
    Frame f = dataset.LoadFrame(index, parts);
    TrainingImage t;
    t.source = dataset.frames()[index].left.string();
    t.image = f.left;
    if (options.labels) {
      t.labels = LoadFrameLabels(dataset, *options.labels, index, labels, false).labels;
    } else {
      t.labels = mapping ? mapping->Apply(f.gt_labels) : f.gt_labels;
    }
    if (options.use_depth) {
      DepthCues cues;
      cues.depth_m = f.gt_depth;
      cues.camera = dataset.rig().left;
      cues.camera_height_m = options.camera_height_m;
      t.depth = std::move(cues);
    }
    return t;
  };
  return set;
}

}  // namespace semap
