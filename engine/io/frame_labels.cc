#include "io/frame_labels.h"

#include <cstdio>
#include <string>

#include "core/error.h"
#include "io/label_image.h"
#include "io/project.h"

namespace semap {
namespace fs = std::filesystem;

std::string FrameStem(int frame) {
  char name[16];
  std::snprintf(name, sizeof(name), "%06d", frame);
  return name;
}

fs::path LabelIndexDir(const fs::path& labels_dir) { return labels_dir / "index"; }
fs::path LabelColorDir(const fs::path& labels_dir) { return labels_dir / "color"; }
fs::path ClassScoresDir(const fs::path& labels_dir) { return labels_dir / "scores"; }

fs::path LabelIndexPath(const fs::path& labels_dir, const std::string& stem) {
  return LabelIndexDir(labels_dir) / (stem + ".png");
}

fs::path LabelColorPath(const fs::path& labels_dir, const std::string& stem) {
  return LabelColorDir(labels_dir) / (stem + ".png");
}

fs::path ClassScoresPath(const fs::path& labels_dir, const std::string& stem) {
  return ClassScoresDir(labels_dir) / (stem + ".npz");
}

bool HasFrameLabels(const fs::path& labels_dir) {
  return fs::is_directory(LabelIndexDir(labels_dir)) ||
         fs::is_directory(ClassScoresDir(labels_dir));
}

bool HasProjectLabels(const fs::path& project) {
  return HasFrameLabels(ProjectLayout(project).LabelsDir());
}

std::string FrameLabelSource::Describe() const {
  if (annotations) return "hand labels " + dir.string();
  return ground_truth ? std::string("ground truth") : dir.string();
}

std::vector<int> FrameLabelSource::Available(const std::vector<int>& frames) const {
  if (!annotations) return frames;
  std::vector<int> labelled;
  for (const int frame : frames) {
    if (fs::exists(dir / (FrameStem(frame) + ".png"))) labelled.push_back(frame);
  }
  return labelled;
}

FrameLabelSource ResolveLabelSource(const std::string& spec, const fs::path& project,
                                    const Dataset& dataset) {
  FrameLabelSource source;
  const fs::path labels_dir = ProjectLayout(project).LabelsDir();
  if (spec == "annotations") {
    source.annotations = true;
    source.dir = ProjectLayout(project).AnnotationLabelsDir();
    if (!fs::is_directory(source.dir)) {
      throw Error(project, "has no hand labels yet (semap annotate " + project.string() + ")");
    }
    return source;
  }
  if (spec == "gt" || (spec == "auto" && !HasProjectLabels(project))) {
    if (!dataset.has_gt_labels()) {
      throw Error(dataset.root(), spec == "gt"
                                      ? "has no ground-truth labels for --labels gt"
                                      : "has no ground-truth labels and " + labels_dir.string() +
                                            " holds no labels; label the frames first");
    }
    source.ground_truth = true;
    return source;
  }
  source.dir = spec == "auto" || spec == "project" ? labels_dir : fs::path(spec);
  if (!HasFrameLabels(source.dir)) {
    throw Error(source.dir, "has no index/ or scores/ folder of frame labels");
  }
  return source;
}

fs::path LabelImageFolder(const std::string& spec, const fs::path& project,
                          const Dataset* dataset) {
  const ProjectLayout layout(project);
  fs::path dir = spec;
  if (spec == "annotations") dir = layout.AnnotationLabelsDir();
  if (spec == "labels" || spec == "project") dir = LabelIndexDir(layout.LabelsDir());
  if (spec == "recursive") dir = LabelIndexDir(layout.RecursiveDir());
  if (spec == "gt") {
    if (dataset == nullptr || !dataset->has_gt_labels()) {
      throw Error(project, "'s dataset has no ground-truth labels");
    }
    dir = dataset->frames().front().gt_labels->parent_path();
  }
  if (!fs::is_directory(dir)) throw Error(dir, "is not a folder of label images");
  return dir;
}

FrameLabels LoadFrameLabels(const Dataset& dataset, const FrameLabelSource& source, int frame,
                            const LabelSet& labels, bool with_scores) {
  FrameLabels out;
  const cv::Size size = dataset.image_size();
  if (source.ground_truth) {
    if (!dataset.has_gt_labels()) {
      throw Error(dataset.root(), "has no ground-truth labels for --labels gt");
    }
    if (dataset.gt_label_set() != labels.name()) {
      throw Error(dataset.root(),
                  "ground-truth labels are " + *dataset.gt_label_set() + ", not " + labels.name());
    }
    out.source = dataset.frames()[frame].gt_labels->string();
    out.labels = dataset.LoadFrame(frame, {false, false, true}).gt_labels;
    return out;
  }
  const fs::path index = source.annotations ? source.dir / (FrameStem(frame) + ".png")
                                            : LabelIndexPath(source.dir, FrameStem(frame));
  const fs::path scores = ClassScoresPath(source.dir, FrameStem(frame));
  const bool has_index = fs::exists(index);
  const bool has_scores = fs::exists(scores) && (with_scores || !has_index);
  if (!has_index && !has_scores) {
    throw Error(source.dir, "has neither " + index.string() + " nor " + scores.string());
  }
  if (has_scores) {
    out.source = scores.string();
    out.scores = ReadClassScores(scores, labels.num_classes());
    if (out.scores->width != size.width || out.scores->height != size.height) {
      throw Error(scores, "scores of " + std::to_string(out.scores->width) + "x" +
                              std::to_string(out.scores->height) + " for images of " +
                              std::to_string(size.width) + "x" + std::to_string(size.height));
    }
  }
  if (has_index) {
    out.source = index.string();
    out.labels = ReadLabelIndexImage(index, labels);
    if (out.labels.size() != size) {
      throw Error(index, "label image of " + std::to_string(out.labels.cols) + "x" +
                             std::to_string(out.labels.rows) + " for images of " +
                             std::to_string(size.width) + "x" + std::to_string(size.height));
    }
  } else {
    out.labels = ArgmaxLabels(*out.scores);
  }
  return out;
}

}  // namespace semap
