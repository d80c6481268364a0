#pragma once
// Hand-labelling a 3D model, without a display: a mesh's face labels and instances with their
// undo history, kept in a project as annotations/mesh_labels.ply (a labelled PLY, geometry
// included, so it stands alone), never losing work like the 2D session: every edit is
// journalled durably (annotations/mesh_journal.jsonl) before it counts, the mesh is saved
// atomically on request, on close and 30 s after the first unsaved change, and a journal left by
// a killed process is replayed when the session opens again. The journal holds each op (in its
// script form), and for a lasso or brush also its result (the faces and their new labels and
// instances), since the view it was drawn in no longer exists when it replays. The viewer's 3D
// tools and annotation scripts both drive it through MeshOps.

#include <QObject>
#include <QString>
#include <QTimer>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/label_set.h"
#include "core/mesh.h"
#include "edit/mesh_ops.h"
#include "io/dataset.h"
#include "io/project.h"
#include "ui/workspace/command_stack.h"

namespace semap::ui {

struct MeshAnnotationSetup {
  /// The project whose annotations/ folder holds the work (created when missing).
  std::filesystem::path project;
  LabelSet labels;
  /// The mesh to start from when the project has no annotations/mesh_labels.ply yet: any PLY
  /// mesh; its face labels and instances, when it has them, are the starting labels.
  std::filesystem::path source;
  /// Unsaved changes are saved after this long; <= 0 disables the timer (scripts).
  int autosave_ms = 30000;
};

/// The mesh `semap annotate --mesh ARG` starts from: ARG itself; "world": a synthetic
/// dataset's world mesh; "" (default): the project's labelled mesh (semantic3d stage), else its
/// fused mesh. Throws semap::Error naming what is missing.
std::filesystem::path MeshToLabel(const ProjectLayout& layout, const Dataset* dataset,
                                  const std::string& arg);

class MeshAnnotationSession : public QObject {
  Q_OBJECT

 public:
  /// Opens annotations/mesh_labels.ply when it exists, else `source`, and replays a journal
  /// left by a crash. Throws semap::Error naming the file when neither can be read, or labels
  /// lie outside the label set.
  explicit MeshAnnotationSession(MeshAnnotationSetup setup, QObject* parent = nullptr);
  /// Saves when dirty (errors are reported, not thrown).
  ~MeshAnnotationSession() override;
  MeshAnnotationSession(const MeshAnnotationSession&) = delete;
  MeshAnnotationSession& operator=(const MeshAnnotationSession&) = delete;

  const LabelSet& labels() const { return setup_.labels; }
  const ProjectLayout& layout() const { return layout_; }
  /// Where the mesh was read from (the project's annotations or the setup's source).
  const std::filesystem::path& opened_from() const { return opened_from_; }
  const TriangleMesh& mesh() const { return mesh_; }
  const MeshTopology& topology() const { return *topology_; }
  const MeshAnnotation& annotation() const { return annotation_; }
  const CommandStack& history() const { return history_; }
  /// Journalled edits replayed when the session opened.
  int recovered() const { return recovered_; }

  /// The faces `op` would select (a preview), see edit/mesh_ops.h.
  std::vector<int> Preview(const MeshOp& op, const MeshView* view) const;
  /// Applies an action as one undo step, journalled first; returns the faces it changed
  /// (none: nothing to do, or the journal could not be written, reported by Message). Lasso
  /// and brush need `view`; undo and redo ops step the history. Consecutive parts of one
  /// action (a brush stroke's segments) with the same non-zero `merge_key` are one undo step.
  size_t Apply(const MeshOp& op, const MeshView* view = nullptr, std::uint64_t merge_key = 0);
  void Undo();
  void Redo();

  bool dirty() const { return !history_.IsClean(); }
  /// Saves annotations/mesh_labels.ply atomically and drops the journal; on failure stays
  /// dirty, `error` (when given) and SaveFailed say why.
  bool Save(std::string* error = nullptr);

  /// The class and instance the tools give.
  int label() const { return label_; }
  void SetLabel(int label);
  int instance() const { return instance_; }
  /// A new instance id, one above every id in use.
  int NewInstance();

 signals:
  /// Faces changed by an edit, undo or redo.
  void Changed(const std::vector<int>& faces);
  void Saved();
  void SaveFailed(const QString& message);
  void Message(const QString& text);

 private:
  class PatchCommand;
  void Push(FacePatch patch, const std::string& name, std::uint64_t merge_key = 0);
  void Journal(const nlohmann::json& entry);
  void ScheduleAutosave();

  MeshAnnotationSetup setup_;
  ProjectLayout layout_;
  std::filesystem::path opened_from_;
  TriangleMesh mesh_;
  std::unique_ptr<MeshTopology> topology_;
  MeshAnnotation annotation_;
  CommandStack history_;
  QTimer autosave_;
  int recovered_ = 0;
  int label_ = 0;
  int instance_ = 0;
  bool replaying_ = false;
};

/// The "mesh" ops of an annotation script (docs/annotation.md), parsed and checked against
/// the session's mesh and label set and, for lasso and brush, the frames of `dataset` (the
/// op's "frame" is a frame index; its points must lie in the image). Throws semap::Error
/// naming `source` and the op's index; nothing runs unless every op is good.
std::vector<MeshOp> ParseMeshScript(const nlohmann::json& ops, const MeshAnnotationSession& session,
                                    const Dataset* dataset, const std::string& source);

/// Runs the ops on the session, lasso and brush in their frame's left camera placed by
/// `world_from_ref` (the face buffer within `max_depth_m`), then saves. Returns the faces
/// changed, summed over the ops.
size_t RunMeshScript(const std::vector<MeshOp>& ops, MeshAnnotationSession& session,
                     const Dataset* dataset, const std::vector<Pose>& world_from_ref,
                     double max_depth_m = 30);

}  // namespace semap::ui
