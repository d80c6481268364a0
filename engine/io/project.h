#pragma once
// The project folder: manifest.json (versioned, written atomically) plus one folder per stage,
// and the one place that names every stage's outputs and the rules for where poses come from.
//
//   PROJECT/manifest.json   {"format": "semap-project", "version": 1, "dataset": {...},
//                            "stages": {"<name>": StageRecord...}, "report": {...}}
//   PROJECT/<stage>/...     the stage's outputs (ProjectLayout)
//
// Stages, commands, the viewer and the exporters find a project's files through ProjectLayout;
// a test (tests/layout_test.cc) fails on a stage output path spelled out anywhere else.

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/pose.h"

namespace semap {

class Dataset;

/// The stages' names: each is its folder in the project and its key in the manifest.
namespace stage_names {
inline constexpr char kCheck[] = "check";
inline constexpr char kDepth[] = "depth";
inline constexpr char kLabels[] = "labels";
inline constexpr char kOdometry[] = "odometry";
inline constexpr char kFusion[] = "fusion";
inline constexpr char kOctree[] = "octree";
inline constexpr char kSemantic3d[] = "semantic3d";
inline constexpr char kGroundmap[] = "groundmap";
inline constexpr char kRecursive[] = "recursive";
inline constexpr char kExport[] = "export";
/// Not a stage: the hand labels of the project (`semap annotate`), a label source like the
/// labels stage.
inline constexpr char kAnnotations[] = "annotations";
/// Not a stage: the labelled mesh after scene edits (`semap edit-mesh`).
inline constexpr char kSceneEdits[] = "scene_edits";
}  // namespace stage_names

/// File names inside the stages' folders, for the modules that write them.
namespace project_files {
inline constexpr char kManifest[] = "manifest.json";
inline constexpr char kBadFrames[] = "bad_frames.json";
inline constexpr char kPoses[] = "poses.txt";
inline constexpr char kMesh[] = "mesh.ply";
inline constexpr char kTiles[] = "tiles";
inline constexpr char kOctoMap[] = "octree.ot";
inline constexpr char kSemanticOctree[] = "octree.sot";
inline constexpr char kLabelledVoxels[] = "labelled_voxels.ply";
inline constexpr char kLabelledMesh[] = "labelled_mesh.ply";
inline constexpr char kGroundMap[] = "map.json";
inline constexpr char kSummary[] = "summary.json";
inline constexpr char kEvaluation[] = "evaluation.json";
}  // namespace project_files

/// Where everything of a project lives. Pure path arithmetic: nothing is read or created.
class ProjectLayout {
 public:
  explicit ProjectLayout(std::filesystem::path dir) : dir_(std::move(dir)) {}

  const std::filesystem::path& dir() const { return dir_; }
  std::filesystem::path Manifest() const { return dir_ / project_files::kManifest; }
  /// PROJECT/<stage>; while that stage runs (Project::BeginStage), its staging folder.
  std::filesystem::path StageDir(std::string_view stage) const {
    return stage == staged_ ? StagingDir(stage) : dir_ / stage;
  }
  /// PROJECT/.staging/<stage>: where a running stage writes, so that the outputs of its last
  /// finished run stay in place, with their manifest record, until the new ones are complete.
  std::filesystem::path StagingDir(std::string_view stage) const { return dir_ / kStaging / stage; }
  /// `path` relative to the project folder, as a manifest's outputs list it ("fusion/mesh.ply"),
  /// also for a path in a stage's staging folder.
  std::string Relative(const std::filesystem::path& path) const;

  /// check: the frames found unreadable.
  std::filesystem::path BadFrames() const;
  /// depth: PROJECT/depth/%06d.pfm (metres).
  std::filesystem::path DepthDir() const { return StageDir(stage_names::kDepth); }
  std::filesystem::path DepthMap(int frame) const;
  /// labels: the frame-labels layout of io/frame_labels.h (index/, color/, scores/).
  std::filesystem::path LabelsDir() const { return StageDir(stage_names::kLabels); }
  /// odometry: KITTI poses of the reference camera.
  std::filesystem::path OdometryPoses() const;
  /// fusion: the merged mesh and the rolling grid's tiles.
  std::filesystem::path FusionMesh() const;
  std::filesystem::path FusionTiles() const;
  /// octree: OctoMap's tree, Semap's semantic tree and its labelled leaves.
  std::filesystem::path OctoMap() const;
  std::filesystem::path SemanticOctree() const;
  /// semantic3d: the labelled mesh.
  std::filesystem::path LabelledMesh() const;
  /// groundmap: map.json and the rasters beside it (groundmap/groundmap_file.h).
  std::filesystem::path GroundMapDir() const { return StageDir(stage_names::kGroundmap); }
  std::filesystem::path GroundMapJson() const;
  /// groundmap/tiles: the map's vote tiles (GroundMap::WriteTiles), which merges add.
  std::filesystem::path GroundMapVotes() const;
  /// recursive: the frame-labels layout of io/frame_labels.h.
  std::filesystem::path RecursiveDir() const { return StageDir(stage_names::kRecursive); }
  /// annotations: hand labels (edit/annotation_store.h): labels/<stem>.png (class ids),
  /// instances/<stem>.png (16-bit instance ids), status.json, journal/<stem>.jsonl.
  std::filesystem::path AnnotationsDir() const { return StageDir(stage_names::kAnnotations); }
  std::filesystem::path AnnotationLabelsDir() const;
  std::filesystem::path AnnotationLabels(const std::string& stem) const;
  std::filesystem::path AnnotationInstances(const std::string& stem) const;
  std::filesystem::path AnnotationStatus() const;
  std::filesystem::path AnnotationJournal(const std::string& stem) const;
  /// annotations/mesh_labels.ply: the hand-labelled 3D model (semantic3d/labelled_mesh_io.h),
  /// and annotations/mesh_journal.jsonl, its edits since it was last saved.
  std::filesystem::path AnnotationMesh() const;
  std::filesystem::path AnnotationMeshJournal() const;
  /// scene_edits/labelled_mesh.ply: the labelled mesh after `semap edit-mesh`, with
  /// scene_edits/edits.json (the edit list it applied) and scene_edits/report.json.
  std::filesystem::path EditedMesh() const;
  std::filesystem::path EditedMeshEdits() const;
  std::filesystem::path EditedMeshReport() const;
  /// scene_edits/dataset: a synthetic dataset re-rendered with the viewer's scene edits;
  /// scene_edits/export: the frames exported from the edited mesh (export-gt's layout).
  std::filesystem::path EditedDataset() const;
  std::filesystem::path EditedExport() const;
  /// report: `semap report`'s page (index.html) and its pictures.
  std::filesystem::path ReportDir() const { return dir_ / "report"; }

  /// The key under which a stage records whether it used the dataset's own poses.
  static constexpr char kGivenPosesKey[] = "given_poses";
  static constexpr char kStaging[] = ".staging";

 private:
  friend class Project;
  std::filesystem::path dir_;
  std::string staged_;  ///< the stage writing into its staging folder, if any
};

/// What a finished stage left behind. `key` identifies the inputs and options it ran with, so a
/// later run can tell whether it is still valid.
struct StageRecord {
  std::string key;
  nlohmann::json options = nlohmann::json::object();
  nlohmann::json summary = nlohmann::json::object();
  std::vector<std::string> outputs;  ///< paths relative to the project folder
  double seconds = 0;
  std::string finished_at;  ///< ISO 8601 UTC
  /// What else identified the stage's inputs when it ran (Stage::fingerprint, e.g. its model
  /// file's size and time), as {"inputs": ...}; empty when nothing did. A merge checks it
  /// against its own, so that segments labelled by another version of a model are refused.
  nlohmann::json stamp = nlohmann::json::object();

  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("key", self.key);
    v("options", self.options);
    v("stamp", self.stamp);
    v("summary", self.summary);
    v("outputs", self.outputs);
    v("seconds", self.seconds);
    v("finished_at", self.finished_at);
  }
};

class Project {
 public:
  static constexpr int kVersion = 1;

  /// Opens PROJECT/manifest.json, or starts a new project when the folder has none. Throws
  /// semap::Error naming the manifest when it is malformed or of another version.
  static Project OpenOrCreate(const std::filesystem::path& dir);
  /// Opens an existing project; throws semap::Error when there is none.
  static Project Open(const std::filesystem::path& dir);
  /// Whether `dir` holds a project (a manifest.json).
  static bool Exists(const std::filesystem::path& dir);

  const std::filesystem::path& dir() const { return layout_.dir(); }
  const ProjectLayout& layout() const { return layout_; }
  std::filesystem::path manifest_path() const { return layout_.Manifest(); }
  /// PROJECT/<stage>, created on demand.
  std::filesystem::path StageDir(const std::string& stage) const;
  /// Whether the stage ran to the end (it has a record).
  bool Has(const std::string& stage) const { return FindStage(stage) != nullptr; }

  const nlohmann::json& dataset() const { return dataset_; }
  void SetDataset(nlohmann::json dataset) { dataset_ = std::move(dataset); }

  const std::map<std::string, StageRecord>& stages() const { return stages_; }
  const StageRecord* FindStage(const std::string& stage) const;
  void RecordStage(const std::string& stage, StageRecord record);

  /// A stage run as a transaction. BeginStage sends the stage's writes to its staging folder
  /// (emptied first: a killed run leaves one behind); CommitStage puts the new folder in place
  /// of the old one and records the stage; AbortStage (a failure or a cancel) removes the
  /// staging folder, and the previous outputs and their record stay as they were. Save the
  /// manifest after CommitStage.
  void BeginStage(const std::string& stage);
  /// Removes what a killed run left behind: the staging folders and the temporary files of
  /// unfinished writes (io/atomic_file.h), everywhere but annotations/, which the viewer may be
  /// writing. Pipeline::Run calls it first; only one run may use a project at a time.
  void RemoveLeftovers() const;
  void CommitStage(const std::string& stage, StageRecord record);
  void AbortStage();

  const nlohmann::json& report() const { return report_; }
  void SetReport(nlohmann::json report) { report_ = std::move(report); }

  /// Writes manifest.json atomically.
  void Save() const;

 private:
  ProjectLayout layout_{""};
  nlohmann::json dataset_ = nlohmann::json::object();
  std::map<std::string, StageRecord> stages_;
  nlohmann::json report_ = nlohmann::json::object();
};

/// Current UTC time as "YYYY-MM-DDTHH:MM:SSZ".
std::string UtcTimestamp();

/// Where camera poses come from. The one rule for every command, stage and view:
///  - "dataset": the dataset's own poses (ground truth, GPS/INS);
///  - "odometry": the project's odometry stage;
///  - "project": the poses the project's stages ran on: the dataset's when they recorded
///    given_poses, else the odometry's when it ran, else the dataset's;
///  - any other text: a KITTI poses file.
struct PoseSource {
  std::string spec = "project";
  /// The poses and what they are ("dataset", "odometry" or the file). `project` may be
  /// null (a bare dataset), `dataset` null (a project whose dataset moved). Throws
  /// semap::Error naming what is missing.
  std::vector<Pose> Resolve(const Project* project, const Dataset* dataset,
                            std::string* described = nullptr) const;
};

}  // namespace semap
