#pragma once
// The viewer's state with no widget and no VTK: the open project or dataset (SceneModel), its
// loaded layers (mesh, octree, ground map, trajectory, the current frame's images), what the
// user chose to see (ViewState), the active tool and the command stack. Slow layers load in
// the background with progress and cancel; every change is announced by a signal, on the
// thread that owns the workspace. The main window, `semap render` and the view benchmark all
// load through it (synchronously for the latter two), so the load sequence exists once.

#include <QObject>
#include <QString>
#include <filesystem>
#include <future>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "core/mesh.h"
#include "ui/workspace/annotation_session.h"
#include "ui/workspace/command_stack.h"
#include "ui/workspace/ground_map_layer.h"
#include "ui/workspace/image_compose.h"
#include "ui/workspace/label_tools.h"
#include "ui/workspace/mesh_annotation.h"
#include "ui/workspace/mesh_coloring.h"
#include "ui/workspace/mesh_tools.h"
#include "ui/workspace/scan_layer.h"
#include "ui/workspace/scene_edit_session.h"
#include "ui/workspace/scene_model.h"
#include "ui/workspace/tool.h"
#include "ui/workspace/view_camera.h"
#include "ui/workspace/view_state.h"
#include "ui/workspace/voxel_layer.h"

namespace semap {
class Progress;
class SemanticOctree;
}  // namespace semap

namespace semap::ui {

/// A mesh as the 3D view draws it.
struct MeshLayer {
  std::string name;  ///< SceneModel::meshes() name
  /// With the semantic3d face confidence in face_quality, if any; shared by the colourings.
  std::shared_ptr<const TriangleMesh> mesh;
  MeshColors colors;
  MeshColoring coloring = MeshColoring::kLabel;  ///< the colouring used
  /// The colouring asked for, when the mesh could not give it (coloring says what it got).
  std::optional<MeshColoring> unavailable;
  /// 3D labelling with hidden classes: the session face of each face drawn, and the drawn
  /// face of each session face (-1: hidden); shared, so that recolouring copies no index.
  struct FaceMap {
    std::vector<int> source_faces, drawn_face;
  };
  std::shared_ptr<const FaceMap> face_map;  ///< null: the session's faces, all drawn
};

class Workspace : public QObject {
  Q_OBJECT

 public:
  explicit Workspace(QObject* parent = nullptr);
  /// Cancels the background loads and waits for them.
  ~Workspace() override;

  /// Loads run on the calling thread and are done when the call returns (offscreen rendering,
  /// benchmarks, tests); errors are thrown instead of reported.
  void SetSynchronous(bool synchronous) { synchronous_ = synchronous; }

  /// Opens a project folder or dataset and loads its visible layers (the ground map at once,
  /// the mesh and the octree in the background). Throws semap::Error naming the path; the
  /// previous state then stays.
  void Open(const std::filesystem::path& path);
  /// Re-reads the open project (e.g. after a pipeline run), keeping the frame and the view.
  void Reload();
  bool is_open() const { return model_.has_value(); }
  /// Requires is_open().
  const SceneModel& model() const { return *model_; }

  const ViewState& view() const { return view_; }
  /// Applies a new view: reloads or recolours the mesh, cuts the octree again, recomposes the
  /// frame, loads a layer that became visible. A mesh name the model lacks is an error
  /// (thrown when synchronous, reported otherwise).
  void SetView(const ViewState& view);
  void SetLayerVisible(SceneLayer layer, bool visible);

  /// The mesh shown (null: none, or still loading).
  std::shared_ptr<const MeshLayer> mesh() const { return mesh_; }
  /// The octree (null: none, not loaded, or still loading) and its cubes at the view's cut.
  const SemanticOctree* octree() const { return octree_.get(); }
  const VoxelSet& voxels() const { return voxels_; }
  const GroundMapLayer* ground_map() const { return ground_map_ ? &*ground_map_ : nullptr; }
  /// Whether a layer is still loading in the background.
  bool loading() const;
  /// Stops the background loads; their layers stay as they were before.
  void CancelLoads();
  /// Seconds the last finished load of each layer ("mesh", "octree", "ground map") took.
  const std::map<std::string, double>& load_seconds() const { return load_seconds_; }

  int current_frame() const { return frame_index_; }
  /// Moves to `frame` (clamped to the frames) and reads its images.
  void SetFrame(int frame);
  /// The current frame's images; null when it could not be read (frame_error() says why).
  const FrameImages* frame() const { return frame_ ? &*frame_ : nullptr; }
  const std::string& frame_error() const { return frame_error_; }
  /// The current frame's LiDAR scan while the points layer is visible (empty without one).
  const ScanPoints& scan() const { return scan_; }
  /// The image view's pixels for the current frame and view (empty without images).
  cv::Mat ComposedFrame() const;
  /// The frame pixel under pixel `composite` of ComposedFrame() (side by side, two images are
  /// stacked); nullopt outside the frame or without one.
  std::optional<cv::Point> FramePixelAt(const cv::Point& composite) const;

  /// Hand labelling (ui/workspace/annotation_session.h): StartAnnotation begins a session on
  /// the open frames (its frames must be the model's), moving to its first unfinished frame;
  /// the frame then follows the workspace's. StopAnnotation saves and ends it.
  void StartAnnotation(AnnotationSetup setup);
  void StopAnnotation();
  /// The session, or null when not labelling.
  AnnotationSession* annotation() { return annotation_.get(); }
  const AnnotationSession* annotation() const { return annotation_.get(); }
  /// Label > Pre-label the neighbours: the open frame's hand labels (saved first) lifted onto
  /// the project's fused mesh and rendered into the frames up to `radius` away that have no
  /// labels yet (semantic3d/propagation.h), which start from them. Returns how many frames got
  /// labels. Throws semap::Error when not labelling a project's frames or it has no fused mesh.
  int PrelabelNeighbours(int radius);
  LabelToolSettings& label_tools() { return label_tools_; }
  const LabelToolSettings& label_tools() const { return label_tools_; }

  /// 3D labelling (ui/workspace/mesh_annotation.h): the session's mesh replaces the mesh layer,
  /// coloured by its labels and recoloured as they change (MeshColorsChanged), and the tool
  /// becomes MeshLabelTool; 2D labelling stops. Throws semap::Error when the session cannot
  /// open (the previous state stays). StopMeshAnnotation saves, ends it and shows the project's
  /// mesh again.
  void StartMeshAnnotation(MeshAnnotationSetup setup);
  void StopMeshAnnotation();
  /// The session, or null when not labelling in 3D.
  MeshAnnotationSession* mesh_annotation() { return mesh_annotation_.get(); }
  const MeshAnnotationSession* mesh_annotation() const { return mesh_annotation_.get(); }
  MeshToolSettings& mesh_tools() { return mesh_tools_; }
  /// Classes the 3D view neither draws nor lets the 3D tools take while labelling the mesh.
  void SetHiddenClasses(std::set<int> classes);
  const MeshToolSettings& mesh_tools() const { return mesh_tools_; }

  /// Scene editing (ui/workspace/scene_edit_session.h) of the open project: a synthetic
  /// dataset's world, else the labelled mesh export-gt renders (semantic3d stage or
  /// annotations). Its scene replaces the mesh layer, coloured by label with the selected
  /// instance highlighted, the tool becomes SceneEditTool, and labelling stops. Throws
  /// semap::Error when the scene cannot open (the previous state stays).
  void StartSceneEdit();
  void StartSceneEdit(SceneEditSetup setup);
  void StopSceneEdit();
  SceneEditSession* scene_edit() { return scene_edit_.get(); }
  const SceneEditSession* scene_edit() const { return scene_edit_.get(); }
  /// Writes the edited scene's ground truth in the background (the "ground truth" load:
  /// LoadProgress, LoadFinished, CancelLoads cancels), then emits SceneReRendered.
  void ReRenderGroundTruth();

  /// The 3D camera for the current frame under view().follow (chase or first person), or
  /// nullopt when the camera is free or there is no pose (or, first person, no intrinsics).
  std::optional<ViewCamera> FollowCamera() const;

  /// Pick markers in 3D, at most two: the last surface points clicked; with two, their distance
  /// is the measurement (InspectTool).
  const std::vector<Vec3>& markers() const { return markers_; }
  void SetMarkers(std::vector<Vec3> markers);

  CommandStack& commands() { return commands_; }
  Tool& tool() { return *tool_; }
  void SetTool(std::unique_ptr<Tool> tool);
  /// A line for the user (pick readouts, notices): emits Message.
  void Report(const std::string& text);

 signals:
  /// A project or dataset was opened (or reloaded): everything may have changed.
  void Opened();
  void MeshChanged();
  /// The mesh layer's colours changed, not its geometry (3D labelling).
  void MeshColorsChanged();
  void VoxelsChanged();
  void GroundMapChanged();
  void FrameChanged(int frame);
  void ScanChanged();
  /// The view state changed (layer visibility, colourings, image options).
  void ViewChanged();
  void LoadProgress(const QString& what, qint64 done, qint64 total);
  /// A background load ended: `error` is empty on success, "cancelled", or the problem.
  void LoadFinished(const QString& what, const QString& error);
  void Message(const QString& text);
  /// Labelling started or stopped.
  void AnnotationChanged();
  /// 3D labelling started or stopped.
  void MeshAnnotationChanged();
  /// Scene editing started or stopped.
  void SceneEditChanged();
  /// The edited scene's ground truth was written: its labels folder (gt_labels or the
  /// export's labels), the edited dataset (synthetic scenes; else empty) and a line saying
  /// what was written.
  void SceneReRendered(const QString& labels, const QString& dataset, const QString& summary);
  void MarkersChanged();

 private:
  struct Job;
  void LoadMesh();
  /// Saves and ends 3D labelling, leaving the mesh layer as it is.
  void CloseMeshAnnotation();
  /// The mesh layer of 3D labelling: the session's faces but the hidden classes', coloured by
  /// label.
  void ShowMeshAnnotation();
  /// The mesh layer of scene editing: the session's scene by label, the selection highlighted.
  void ShowSceneEdit();
  void LoadOctree();
  void LoadGroundMap();
  void UpdateVoxels();
  void ReadFrame();
  void UpdateScan();
  /// Runs `work` in the background (or inline when synchronous) and hands its result to
  /// `done` on the workspace's thread, unless a newer job of the same `what` replaced it.
  template <class Result>
  void RunJob(const std::string& what, std::function<Result(Progress&)> work,
              std::function<void(Result)> done);
  void ReapJobs();

  bool synchronous_ = false;
  std::optional<SceneModel> model_;
  ViewState view_;
  std::shared_ptr<const MeshLayer> mesh_;
  std::shared_ptr<const SemanticOctree> octree_;
  std::filesystem::path octree_path_;  ///< of octree_, or the one loading
  VoxelSet voxels_;
  std::optional<GroundMapLayer> ground_map_;
  std::vector<Vec3> markers_;
  int frame_index_ = 0;
  std::optional<FrameImages> frame_;
  int step_ = 1;  ///< direction of the last frame step
  /// The frame after the current one in the step's direction, read in the background.
  struct Prefetch {
    int index;
    std::future<FrameImages> images;
  };
  std::optional<Prefetch> prefetch_;
  std::string frame_error_;
  ScanPoints scan_;
  CommandStack commands_;
  std::unique_ptr<AnnotationSession> annotation_;
  LabelToolSettings label_tools_;
  std::unique_ptr<MeshAnnotationSession> mesh_annotation_;
  MeshToolSettings mesh_tools_;
  std::unique_ptr<SceneEditSession> scene_edit_;
  std::unique_ptr<Tool> tool_;
  std::vector<std::shared_ptr<Job>> jobs_;
  std::map<std::string, double> load_seconds_;
  std::uint64_t job_serial_ = 0;
};

}  // namespace semap::ui
