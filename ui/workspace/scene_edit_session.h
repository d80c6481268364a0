#pragma once
// Editing a project's labelled scene in the viewer, without a display: select a vehicle, move
// it, turn it, delete, duplicate or insert one, each action one edit of the scene edit list
// (io/scene_edits.h) and one undoable command; the list is saved in the project
// (scene_edits/edits.json, atomically) after every change, and reopened from there.
//
// Two kinds of scene, one list:
//  - a synthetic dataset (its synth.json): the world is rebuilt with the edits
//    (synth/scene_edit.h), exact, and "re-render" writes the edited dataset with
//    WriteSynthSequence (scene_edits/dataset);
//  - any other project: its labelled mesh is edited itself (semantic3d/mesh_scene_edit.h), and
//    "re-render" writes the edited mesh (scene_edits/labelled_mesh.ply) and exports every
//    frame from it (scene_edits/export, export-gt's layout).
// The scene shown is a labelled mesh either way: the world's SceneMesh() or the edited mesh.

#include <QObject>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <opencv2/core/types.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/label_set.h"
#include "core/mesh.h"
#include "core/progress.h"
#include "io/dataset.h"
#include "io/project.h"
#include "io/scene_edits.h"
#include "semantic3d/mesh_scene_edit.h"
#include "synth/sequence.h"
#include "ui/workspace/command_stack.h"

namespace semap::ui {

struct SceneEditSetup {
  std::filesystem::path project;
  LabelSet labels;
  /// A synthetic dataset to edit exactly; else the labelled mesh `mesh` is edited, and the
  /// re-render exports it into `dataset`'s frames at `poses` (world_from_ref, one per frame).
  /// The image view's selection uses `dataset` and `poses` for both kinds.
  std::optional<std::filesystem::path> synthetic;
  std::filesystem::path mesh;
  std::optional<Dataset> dataset;
  std::vector<Pose> poses;
};

class SceneEditSession : public QObject {
  Q_OBJECT

 public:
  /// Opens the scene and the project's edit list when it has one (replayed). Throws
  /// semap::Error naming the file that cannot be read or the edit that does not apply.
  explicit SceneEditSession(SceneEditSetup setup, QObject* parent = nullptr);
  ~SceneEditSession() override;
  SceneEditSession(const SceneEditSession&) = delete;
  SceneEditSession& operator=(const SceneEditSession&) = delete;

  bool synthetic() const { return synthetic_.has_value(); }
  const LabelSet& labels() const { return setup_.labels; }
  const ProjectLayout& layout() const { return layout_; }
  /// The scene as edited so far: face labels and instances filled.
  std::shared_ptr<const TriangleMesh> mesh() const { return mesh_; }
  const SceneEdits& edits() const { return edits_; }
  /// The scene's instances (vehicles flagged), ascending id.
  const std::vector<MeshInstance>& instances() const { return instances_; }
  const MeshInstance* Find(uint32_t id) const;

  std::optional<uint32_t> selected() const { return selected_; }
  /// Selects an instance of the scene (nullopt: none); emits SelectionChanged.
  void Select(std::optional<uint32_t> id);

  /// The instance frame `frame`'s left camera sees at `pixel` in the edited scene (the
  /// dataset's camera at the setup's poses), if any; nullopt without poses.
  std::optional<uint32_t> InstanceAt(int frame, cv::Point2d pixel) const;
  /// The outline, in frame pixels, of what frame `frame` sees of the selected instance (empty:
  /// no selection, or not in view).
  std::vector<std::vector<cv::Point>> SelectionOutline(int frame) const;

  /// Applies one more edit as an undoable command: false, with the reason, when it does not
  /// apply (an unknown instance, a non-vehicle, an overlap is only a warning in `error`).
  bool Apply(const SceneEdit& edit, std::string* error);
  /// The edit list is empty or saved.
  CommandStack& history() { return history_; }
  void Undo() { history_.Undo(); }
  void Redo() { history_.Redo(); }

  /// Writes the ground truth of the edited scene (see above) and returns the folder holding
  /// it; a copy of the session's state, so it may run on another thread. Throws semap::Error
  /// or semap::Cancelled.
  struct ReRendered {
    std::filesystem::path dataset;  ///< synthetic: the edited dataset
    std::filesystem::path labels;   ///< its gt_labels folder, or the export's labels folder
    std::string summary;
  };
  std::function<ReRendered(Progress&)> ReRenderJob() const;

 signals:
  /// The scene changed (an edit, undo, redo): mesh(), edits(), instances().
  void Changed();
  void SelectionChanged();
  void Message(const QString& text);

 private:
  class EditCommand;
  /// The scene with edits_ applied, from the base (replay) or from the current scene and one
  /// more edit (step); throws semap::Error.
  struct State {
    std::shared_ptr<const TriangleMesh> mesh;
    std::shared_ptr<const synth::World> world;
    std::vector<std::string> warnings;
  };
  State Replay(const SceneEdits& edits) const;
  State Step(const SceneEdit& edit) const;
  /// `edits` applied to a copy of `world` (synthetic) or `mesh`.
  State Edited(const synth::World* world, const TriangleMesh* mesh, const SceneEdits& edits) const;
  void Adopt(State state, SceneEdits edits);
  void SaveEdits();

  /// The face buffer of the edited scene in a frame's left camera (cached for one frame).
  cv::Mat FrameFaces(int frame) const;
  mutable struct {
    int frame = -1;
    const TriangleMesh* mesh = nullptr;
    cv::Mat faces;
  } face_cache_;

  SceneEditSetup setup_;
  ProjectLayout layout_;
  std::optional<SynthOptions> synthetic_;
  std::shared_ptr<const synth::World> base_world_, world_;
  std::shared_ptr<const TriangleMesh> base_mesh_, mesh_;
  SceneEdits edits_;
  std::vector<MeshInstance> instances_;
  std::optional<uint32_t> selected_;
  CommandStack history_;
};

}  // namespace semap::ui
