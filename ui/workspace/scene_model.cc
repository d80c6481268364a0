#include "ui/workspace/scene_model.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "core/error.h"
#include "io/frame_labels.h"
#include "io/image_io.h"
#include "io/label_image.h"
#include "io/pfm.h"
#include "io/project.h"

namespace semap::ui {
namespace fs = std::filesystem;

namespace {

bool EndsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

bool IsMeshOutput(const std::string& relative_path) {
  const fs::path path(relative_path);
  const std::string name = path.filename().string();
  if (path.parent_path().filename() == "tiles") return false;
  return name == project_files::kMesh || EndsWith(name, "_mesh.ply");
}

SceneModel SceneModel::Open(const fs::path& path) {
  SceneModel model;
  model.source_ = path;
  if (!fs::exists(path)) throw Error(path, "does not exist");
  std::optional<Project> project;
  if (fs::is_directory(path) && Project::Exists(path)) {
    model.project_dir_ = path;
    project = Project::Open(path);
    for (const auto& [name, record] : project->stages()) model.stages_.push_back(name);
    // The dataset may have moved since the run; the project's own outputs still show.
    const auto dataset_path = project->dataset().find("path");
    if (dataset_path != project->dataset().end() && dataset_path->is_string() &&
        fs::exists(dataset_path->get<std::string>())) {
      const fs::path source = dataset_path->get<std::string>();
      if (IsPlainImageFolder(source)) {
        model.images_ = ListImageFiles(source);  // a labelling project of an image folder
      } else {
        model.dataset_ = Dataset::Open(source);
      }
    }
    model.FindProjectOutputs(*project);
  } else if (IsPlainImageFolder(path)) {
    model.images_ = ListImageFiles(path);
  } else {
    model.dataset_ = Dataset::Open(path);
  }
  if (model.dataset_ && model.dataset_->gt_label_set()) {
    model.labels_ = LabelSet::Load(*model.dataset_->gt_label_set());
  } else {
    model.labels_ = LabelSet::Load("road13");  // the classes the semantic stages predict
  }
  // The poses the project's stages ran on (io/project.h PoseSource); none is not an error here.
  try {
    model.trajectory_ = PoseSource{"project"}.Resolve(project ? &*project : nullptr,
                                                      model.dataset_ ? &*model.dataset_ : nullptr,
                                                      &model.trajectory_source_);
  } catch (const Error&) {
    model.trajectory_.clear();
    model.trajectory_source_.clear();
  }
  if (model.dataset_ && model.dataset_->world_mesh() && fs::exists(*model.dataset_->world_mesh())) {
    model.meshes_.push_back({"world", *model.dataset_->world_mesh()});
  }
  model.has_labels_ = model.has_labels_ || (model.dataset_ && model.dataset_->has_gt_labels()) ||
                      model.labels_dir_.has_value() ||
                      std::any_of(model.meshes_.begin(), model.meshes_.end(),
                                  [](const MeshSource& m) { return m.name != "fusion"; });
  return model;
}

void SceneModel::FindProjectOutputs(const Project& project) {
  const ProjectLayout& layout = project.layout();
  // The labels stage's predictions (io/frame_labels.h).
  if (fs::is_directory(LabelIndexDir(layout.LabelsDir()))) labels_dir_ = layout.LabelsDir();
  for (const auto& [stage, record] : project.stages()) {
    for (const std::string& output : record.outputs) {
      const fs::path file = layout.dir() / output;
      if (IsMeshOutput(output) && fs::exists(file)) meshes_.push_back({stage, file});
    }
  }
  if (project.Has(stage_names::kOctree) && fs::exists(layout.SemanticOctree())) {
    octree_file_ = layout.SemanticOctree();
  }
  // A map with no observed cell (no usable frame) is no layer.
  if (const StageRecord* map = project.FindStage(stage_names::kGroundmap);
      map != nullptr && map->summary.value("observed_cells", 1) > 0 &&
      fs::exists(layout.GroundMapJson())) {
    map_file_ = layout.GroundMapJson();
  }
  if (project.Has(stage_names::kDepth)) layout_ = layout;
  // Labelled layers of the project itself (the dataset's ground truth is checked by Open).
  const StageRecord* octree = project.FindStage(stage_names::kOctree);
  has_labels_ = fs::is_directory(layout.AnnotationLabelsDir()) || map_file_.has_value() ||
                (octree != nullptr && octree->summary.value("labelled_leaves", 0) > 0);
}

std::string SceneModel::FrameStem(int index) const {
  if (!images_.empty()) return images_.at(index).stem().string();
  return semap::FrameStem(index);
}

std::vector<std::pair<int, int>> SceneModel::TrajectoryPieces() const {
  const int n = static_cast<int>(trajectory_.size());
  if (!dataset_ || dataset_->size() != n) return {{0, n}};
  std::vector<std::pair<int, int>> pieces;
  for (const DatasetDrive& drive : dataset_->drives()) pieces.emplace_back(drive.first, drive.end);
  return pieces;
}

int SceneModel::num_frames() const {
  if (dataset_) return dataset_->size();
  if (!images_.empty()) return static_cast<int>(images_.size());
  return static_cast<int>(trajectory_.size());
}

FrameImages SceneModel::LoadFrame(int index) const {
  FrameImages images;
  images.index = index;
  if (index >= 0 && index < static_cast<int>(images_.size())) {
    images.left = ReadImage(images_[index], ImageMode::kColor);
  }
  if (dataset_ && index >= 0 && index < dataset_->size()) {
    const FramePaths& paths = dataset_->frames()[index];
    images.left = ReadImage(paths.left);
    if (paths.right && fs::exists(*paths.right)) images.right = ReadImage(*paths.right);
    if (paths.gt_labels && fs::exists(*paths.gt_labels)) {
      images.gt_labels = ReadLabelIndexImage(*paths.gt_labels, labels_);
    }
    if (paths.gt_depth && fs::exists(*paths.gt_depth)) images.gt_depth = ReadPfm(*paths.gt_depth);
  }
  if (layout_) {
    const fs::path file = layout_->DepthMap(index);
    if (fs::exists(file)) images.pred_depth = ReadPfm(file);
  }
  if (labels_dir_) {
    const fs::path file = LabelIndexPath(*labels_dir_, FrameStem(index));
    if (fs::exists(file)) images.pred_labels = ReadLabelIndexImage(file, labels_);
  }
  return images;
}

std::string SceneModel::Describe() const {
  std::ostringstream out;
  out << (project_dir_      ? "project "
          : images_.empty() ? "dataset "
                            : "image folder ")
      << source_.string();
  if (!images_.empty()) out << " (" << images_.size() << " images)";
  if (dataset_) out << " (" << dataset_->kind() << ", " << dataset_->size() << " frames)";
  out << "; meshes:";
  if (meshes_.empty()) out << " none";
  for (const MeshSource& mesh : meshes_) out << " " << mesh.name;
  out << "; trajectory: " << (trajectory_.empty() ? "none" : trajectory_source_);
  out << "; octree: " << (octree_file_ ? "yes" : "none");
  out << "; map: " << (map_file_ ? "yes" : "none");
  return out.str();
}

std::optional<size_t> ChooseMesh(const SceneModel& model, const std::string& name,
                                 MeshColoring coloring) {
  const auto& meshes = model.meshes();
  if (!name.empty()) {
    std::string known;
    for (size_t i = 0; i < meshes.size(); ++i) {
      if (meshes[i].name == name) return i;
      known += (known.empty() ? "" : ", ") + meshes[i].name;
    }
    throw Error(model.source(),
                "has no mesh \"" + name + "\" (meshes: " + (known.empty() ? "none" : known) + ")");
  }
  if (meshes.empty()) return std::nullopt;
  // Face labels: the world's and the semantic stages' meshes; confidence: semantic3d's; the
  // fusion mesh carries RGB.
  if (coloring == MeshColoring::kLabel || coloring == MeshColoring::kConfidence) {
    for (size_t i = 0; i < meshes.size(); ++i) {
      if (meshes[i].name == "world" || meshes[i].name.find("semantic") != std::string::npos) {
        return i;
      }
    }
  }
  return 0;
}

int FrustumStride(int num_frames) { return std::max(1, (num_frames + 149) / 150); }

}  // namespace semap::ui
