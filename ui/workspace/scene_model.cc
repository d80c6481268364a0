#include "ui/scene_model.h"

#include <cstdio>
#include <sstream>

#include "core/error.h"
#include "io/image_io.h"
#include "io/kitti.h"
#include "io/label_image.h"
#include "io/pfm.h"
#include "io/project.h"

namespace semap::ui {
namespace fs = std::filesystem;

namespace {

std::string FrameName(int index, const char* extension) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d%s", index, extension);
  return name;
}

bool EndsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

bool IsMeshOutput(const std::string& relative_path) {
  const fs::path path(relative_path);
  const std::string name = path.filename().string();
  if (path.parent_path().filename() == "tiles") return false;
  return name == "mesh.ply" || EndsWith(name, "_mesh.ply");
}

SceneModel SceneModel::Open(const fs::path& path) {
  SceneModel model;
  model.source_ = path;
  if (!fs::exists(path)) throw Error(path, "does not exist");
  if (fs::is_directory(path) && fs::exists(path / "manifest.json")) {
    model.project_dir_ = path;
    const Project project = Project::Open(path);
    for (const auto& [name, record] : project.stages()) model.stages_.push_back(name);
    // The dataset may have moved since the run; the project's own outputs still show.
    const auto dataset_path = project.dataset().find("path");
    if (dataset_path != project.dataset().end() && dataset_path->is_string() &&
        fs::exists(dataset_path->get<std::string>())) {
      model.dataset_ = Dataset::Open(dataset_path->get<std::string>());
    }
    model.FindProjectOutputs();
  } else {
    model.dataset_ = Dataset::Open(path);
  }
  if (model.dataset_ && model.dataset_->gt_label_set()) {
    model.labels_ = LabelSet::Load(*model.dataset_->gt_label_set());
  } else {
    model.labels_ = LabelSet::Load("road13");  // the classes the semantic stages predict
  }
  if (model.trajectory_.empty() && model.dataset_ && model.dataset_->has_poses()) {
    model.trajectory_ = model.dataset_->poses();
    model.trajectory_source_ = "dataset";
  }
  if (model.dataset_ && model.dataset_->world_mesh() && fs::exists(*model.dataset_->world_mesh())) {
    model.meshes_.push_back({"world", *model.dataset_->world_mesh()});
  }
  return model;
}

void SceneModel::FindProjectOutputs() {
  const Project project = Project::Open(*project_dir_);
  // The labels stage's predictions (io/frame_labels.h).
  if (fs::is_directory(*project_dir_ / "labels" / "index")) {
    labels_dir_ = *project_dir_ / "labels" / "index";
  }
  for (const auto& [stage, record] : project.stages()) {
    for (const std::string& output : record.outputs) {
      const fs::path file = *project_dir_ / output;
      if (!fs::exists(file)) continue;
      if (IsMeshOutput(output)) meshes_.push_back({stage, file});
    }
    for (const std::string& output : record.outputs) {
      const fs::path file = *project_dir_ / output;
      if (stage == "octree" && file.extension() == ".sot" && fs::exists(file)) octree_file_ = file;
      if (stage == "groundmap" && file.filename() == "map.json" && fs::exists(file)) {
        map_file_ = file;
      }
    }
  }
  if (project.FindStage("depth") != nullptr) depth_dir_ = *project_dir_ / "depth";
  const fs::path odometry = *project_dir_ / "odometry" / "poses.txt";
  if (project.FindStage("odometry") != nullptr && fs::exists(odometry)) {
    trajectory_ = ReadKittiPoses(odometry);
    trajectory_source_ = "odometry";
  }
}

int SceneModel::num_frames() const {
  if (dataset_) return dataset_->size();
  return static_cast<int>(trajectory_.size());
}

FrameImages SceneModel::LoadFrame(int index) const {
  FrameImages images;
  images.index = index;
  if (dataset_ && index >= 0 && index < dataset_->size()) {
    const FramePaths& paths = dataset_->frames()[index];
    images.left = ReadImage(paths.left);
    if (paths.right && fs::exists(*paths.right)) images.right = ReadImage(*paths.right);
    if (paths.gt_labels && fs::exists(*paths.gt_labels)) {
      images.gt_labels = ReadLabelIndexImage(*paths.gt_labels, labels_);
    }
    if (paths.gt_depth && fs::exists(*paths.gt_depth)) images.gt_depth = ReadPfm(*paths.gt_depth);
  }
  if (depth_dir_) {
    const fs::path file = *depth_dir_ / FrameName(index, ".pfm");
    if (fs::exists(file)) images.pred_depth = ReadPfm(file);
  }
  if (labels_dir_) {
    const fs::path file = *labels_dir_ / FrameName(index, ".png");
    if (fs::exists(file)) images.pred_labels = ReadLabelIndexImage(file, labels_);
  }
  return images;
}

std::string SceneModel::Describe() const {
  std::ostringstream out;
  out << (project_dir_ ? "project " : "dataset ") << source_.string();
  if (dataset_) out << " (" << dataset_->kind() << ", " << dataset_->size() << " frames)";
  out << "; meshes:";
  if (meshes_.empty()) out << " none";
  for (const MeshSource& mesh : meshes_) out << " " << mesh.name;
  out << "; trajectory: " << (trajectory_.empty() ? "none" : trajectory_source_);
  out << "; octree: " << (octree_file_ ? "yes" : "none");
  out << "; map: " << (map_file_ ? "yes" : "none");
  return out.str();
}

}  // namespace semap::ui
