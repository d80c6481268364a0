#pragma once
// What the viewer shows: a project folder (manifest.json and the stages' outputs) or a bare
// dataset, opened without reading meshes or pixels. Every layer is present only when its file
// exists, so the viewer gains views as stages land; nothing is made up for a missing layer.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/label_set.h"
#include "core/pose.h"
#include "io/dataset.h"
#include "io/project.h"
#include "ui/workspace/mesh_coloring.h"

namespace semap::ui {

/// A mesh the 3D view can show.
struct MeshSource {
  std::string name;  ///< "world" (the synthetic world's ground truth) or the stage's name
  std::filesystem::path path;
};

/// The pixels of one frame the image view composes. Empty Mats where the data is missing.
struct FrameImages {
  int index = 0;
  cv::Mat left, right;             ///< BGR or grayscale
  cv::Mat gt_labels, pred_labels;  ///< CV_8UC1 class ids
  cv::Mat gt_depth, pred_depth;    ///< CV_32FC1 metres, 0 = none
};

class SceneModel {
 public:
  /// Opens a project folder (it has manifest.json; its dataset is opened from the manifest's
  /// path when that still exists), a dataset (anything Dataset::Open takes) or a plain folder
  /// of images (io/dataset.h IsPlainImageFolder: images only, e.g. CamVid). Throws
  /// semap::Error naming the path when it is none of them.
  static SceneModel Open(const std::filesystem::path& path);

  /// Project folder, or nullopt when a bare dataset was opened.
  const std::optional<std::filesystem::path>& project_dir() const { return project_dir_; }
  const std::optional<Dataset>& dataset() const { return dataset_; }
  /// Folder or file the model was opened from.
  const std::filesystem::path& source() const { return source_; }
  const LabelSet& labels() const { return labels_; }
  int num_frames() const;
  /// The file stem of frame `index`'s labels: "%06d" for a dataset, the image's own stem for an
  /// image folder.
  std::string FrameStem(int index) const;
  /// The images of a plain image folder (empty otherwise).
  const std::vector<std::filesystem::path>& images() const { return images_; }

  /// Camera trajectory (world_from_cam of the reference camera): the poses the project's stages
  /// ran on (PoseSource "project": the dataset's with given_poses, else the odometry's, else the
  /// dataset's); empty when there are none. trajectory_source() says which.
  const std::vector<Pose>& trajectory() const { return trajectory_; }
  const std::string& trajectory_source() const { return trajectory_source_; }
  /// The trajectory's drives, [first, end) frame ranges: one for a drive, several for an area
  /// (io/area.cc), which are drawn apart rather than joined end to start.
  std::vector<std::pair<int, int>> TrajectoryPieces() const;
  /// Meshes in display priority order (stage outputs first, then the world's ground truth).
  const std::vector<MeshSource>& meshes() const { return meshes_; }
  /// The octree stage's semantic tree (PROJECT/octree/octree.sot) and the ground map stage's
  /// georeference (PROJECT/groundmap/map.json, ui/ground_map_layer.h), when the project has them.
  const std::optional<std::filesystem::path>& octree_file() const { return octree_file_; }
  const std::optional<std::filesystem::path>& map_file() const { return map_file_; }
  /// Whether anything is labelled: ground truth, the labels stage's predictions, hand labels,
  /// a labelled mesh, octree or ground map. Without labels the legend's classes say nothing.
  bool HasLabels() const { return has_labels_; }
  /// Stage names recorded in the project's manifest.
  const std::vector<std::string>& stages() const { return stages_; }

  /// Reads what exists of frame `index`: dataset images and ground truth, predicted depth (the
  /// depth stage's) and predicted labels (the labels stage's index images).
  /// Throws semap::Error naming a file that exists but cannot be read.
  FrameImages LoadFrame(int index) const;

  /// One line for the status bar: what was opened and which layers exist.
  std::string Describe() const;

 private:
  void FindProjectOutputs(const Project& project);

  std::filesystem::path source_;
  std::optional<std::filesystem::path> project_dir_;
  std::optional<Dataset> dataset_;
  std::vector<std::filesystem::path> images_;
  LabelSet labels_;
  std::vector<Pose> trajectory_;
  std::string trajectory_source_;
  std::vector<MeshSource> meshes_;
  std::optional<std::filesystem::path> octree_file_, map_file_;
  std::optional<ProjectLayout> layout_;  ///< when the project has depth maps
  std::optional<std::filesystem::path> labels_dir_;
  std::vector<std::string> stages_;
  bool has_labels_ = false;
};

/// Mesh-like stage outputs: "<stage>/mesh.ply" or "<stage>/<name>_mesh.ply" (tiles excluded).
bool IsMeshOutput(const std::string& relative_path);

/// Index into model.meshes() of the mesh named `name` (empty: the first that supports
/// `coloring`, else the first); nullopt when the model has no mesh. Throws semap::Error
/// listing the meshes when `name` is not one of them.
std::optional<size_t> ChooseMesh(const SceneModel& model, const std::string& name,
                                 MeshColoring coloring);

/// Frustum spacing that keeps at most ~150 frustums on screen.
int FrustumStride(int num_frames);

}  // namespace semap::ui
