#include "ui/workspace/mesh_annotation.h"

#include <algorithm>
#include <optional>

#include "core/error.h"
#include "edit/annotation_store.h"
#include "io/atomic_file.h"
#include "io/ply.h"
#include "semantic3d/face_buffer.h"
#include "semantic3d/labelled_mesh_io.h"
#include "semantic3d/semantic3d_sequence.h"

namespace semap::ui {
namespace fs = std::filesystem;

class MeshAnnotationSession::PatchCommand : public Command {
 public:
  PatchCommand(MeshAnnotationSession* session, FacePatch patch, std::string name,
               std::uint64_t merge_key)
      : session_(session),
        patch_(std::move(patch)),
        name_(std::move(name)),
        merge_key_(merge_key) {}
  std::string name() const override { return name_; }
  void Redo() override {
    patch_.Apply(session_->annotation_);
    emit session_->Changed(patch_.faces);
  }
  void Undo() override {
    patch_.Revert(session_->annotation_);
    emit session_->Changed(patch_.faces);
  }
  std::size_t bytes() const override { return sizeof(*this) + patch_.bytes(); }
  std::uint64_t merge_key() const override { return merge_key_; }
  bool MergeWith(Command& next) override {
    auto* other = dynamic_cast<PatchCommand*>(&next);
    if (other == nullptr) return false;
    patch_ = FacePatch::Merge(patch_, other->patch_);
    return true;
  }

 private:
  MeshAnnotationSession* session_;
  FacePatch patch_;
  std::string name_;
  std::uint64_t merge_key_;
};

fs::path MeshToLabel(const ProjectLayout& layout, const Dataset* dataset, const std::string& arg) {
  if (arg == "world") {
    if (dataset == nullptr || !dataset->world_mesh()) {
      throw Error(layout.dir(), "--mesh world needs a synthetic dataset (its world mesh)");
    }
    return *dataset->world_mesh();
  }
  if (!arg.empty()) return arg;
  if (fs::exists(layout.LabelledMesh())) return layout.LabelledMesh();
  if (fs::exists(layout.FusionMesh())) return layout.FusionMesh();
  throw Error(layout.dir(), "has no mesh to label (no semantic3d or fusion stage); give --mesh");
}

MeshAnnotationSession::MeshAnnotationSession(MeshAnnotationSetup setup, QObject* parent)
    : QObject(parent), setup_(std::move(setup)), layout_(setup_.project) {
  const uint8_t void_id = setup_.labels.has_void() ? setup_.labels.void_id() : 255;
  opened_from_ = fs::exists(layout_.AnnotationMesh()) ? layout_.AnnotationMesh() : setup_.source;
  if (opened_from_.empty()) {
    throw Error(layout_.AnnotationsDir(), "has no labelled mesh yet; give the mesh to label");
  }
  if (!fs::exists(opened_from_)) throw Error(opened_from_, "does not exist");
  mesh_ = ReadPlyMesh(opened_from_);
  if (mesh_.faces.empty()) throw Error(opened_from_, "has no faces to label");
  annotation_.labels = mesh_.face_labels.size() == mesh_.faces.size()
                           ? mesh_.face_labels
                           : std::vector<uint8_t>(mesh_.faces.size(), void_id);
  for (size_t f = 0; f < annotation_.labels.size(); ++f) {
    const uint8_t id = annotation_.labels[f];
    if (!setup_.labels.IsClass(id) && id != void_id) {
      throw Error(opened_from_, "face " + std::to_string(f) + " has label " + std::to_string(id) +
                                    ", not a class of label set " + setup_.labels.name());
    }
  }
  annotation_.instances = mesh_.face_instances.size() == mesh_.faces.size()
                              ? mesh_.face_instances
                              : std::vector<uint32_t>(mesh_.faces.size(), 0);
  topology_ = std::make_unique<MeshTopology>(mesh_);
  autosave_.setSingleShot(true);
  connect(&autosave_, &QTimer::timeout, this, [this] { Save(); });

  // A journal left by a killed process applies to the saved file it was started from (none
  // yet: the journal's base is 0, and it applies to the source).
  {
    replaying_ = true;
    for (const JournalEntry& e :
         ReadJournalEntries(layout_.AnnotationMeshJournal(), layout_.AnnotationMesh())) {
      const std::string op = e.json.value("op", "");
      if (op == "undo") {
        history_.Undo();
      } else if (op == "redo") {
        history_.Redo();
      } else if (!e.json.contains("faces")) {  // an op that needs no view: replayed as such
        const MeshOp replayed = MeshOp::FromJson(e.json, e.where);
        replayed.Check(mesh_.num_faces(), setup_.labels, e.where);
        Push(ComputeMeshEdit(*topology_, annotation_, replayed, setup_.labels, nullptr), op);
      } else {
        const auto& faces = e.json.at("faces");
        const auto& labels = e.json.at("labels");
        const auto& instances = e.json.at("instances");
        if (!faces.is_array() || faces.size() != labels.size() ||
            faces.size() != instances.size()) {
          throw Error(e.where, "a mesh journal entry needs faces, labels and instances alike");
        }
        FacePatch patch;
        for (size_t k = 0; k < faces.size(); ++k) {
          const int f = faces[k].get<int>();
          if (f < 0 || static_cast<size_t>(f) >= mesh_.faces.size()) {
            throw Error(e.where, "face " + std::to_string(f) + " is not in the mesh");
          }
          patch.faces.push_back(f);
          patch.label_before.push_back(annotation_.labels[f]);
          patch.instance_before.push_back(annotation_.instances[f]);
          patch.label_after.push_back(labels[k].get<uint8_t>());
          patch.instance_after.push_back(instances[k].get<uint32_t>());
        }
        Push(std::move(patch), op, e.json.value("stroke", std::uint64_t{0}));
      }
      ++recovered_;
    }
    replaying_ = false;
    // Replayed edits are unsaved: the journal stays until the next save.
    if (recovered_ > 0) ScheduleAutosave();
  }
  for (const uint32_t id : annotation_.instances) {
    instance_ = std::max(instance_, static_cast<int>(id));
  }
}

MeshAnnotationSession::~MeshAnnotationSession() {
  if (!dirty()) return;
  std::string error;
  if (!Save(&error)) std::fprintf(stderr, "semap: %s\n", error.c_str());
}

std::vector<int> MeshAnnotationSession::Preview(const MeshOp& op, const MeshView* view) const {
  return OpFaces(*topology_, annotation_, op, view);
}

size_t MeshAnnotationSession::Apply(const MeshOp& op, const MeshView* view,
                                    std::uint64_t merge_key) {
  if (op.kind == MeshOp::Kind::kUndo) {
    Undo();
    return 0;
  }
  if (op.kind == MeshOp::Kind::kRedo) {
    Redo();
    return 0;
  }
  FacePatch patch = ComputeMeshEdit(*topology_, annotation_, op, setup_.labels, view);
  if (patch.empty()) return 0;
  // An op that needs no view replays exactly from the same state; a lasso or brush keeps its
  // result, since the view it was drawn in is gone.
  nlohmann::json entry = op.ToJson();
  if (op.needs_view()) {
    if (merge_key != 0) entry["stroke"] = merge_key;  // replays as one undo step again
    entry["faces"] = patch.faces;
    entry["labels"] = patch.label_after;
    entry["instances"] = patch.instance_after;
  }
  try {
    Journal(entry);
  } catch (const Error& e) {
    emit Message(QString::fromStdString(std::string("not applied: ") + e.what()));
    return 0;
  }
  const size_t changed = patch.faces.size();
  Push(std::move(patch), MeshOpName(op.kind), merge_key);
  return changed;
}

void MeshAnnotationSession::Push(FacePatch patch, const std::string& name,
                                 std::uint64_t merge_key) {
  history_.Push(std::make_unique<PatchCommand>(this, std::move(patch), name, merge_key));
  if (!replaying_) ScheduleAutosave();
}

void MeshAnnotationSession::Undo() {
  if (!history_.CanUndo()) return;
  if (!replaying_) Journal({{"op", "undo"}});
  history_.Undo();
  ScheduleAutosave();
}

void MeshAnnotationSession::Redo() {
  if (!history_.CanRedo()) return;
  if (!replaying_) Journal({{"op", "redo"}});
  history_.Redo();
  ScheduleAutosave();
}

void MeshAnnotationSession::Journal(const nlohmann::json& entry) {
  if (replaying_) return;
  EnsureWritableDir(layout_.AnnotationsDir());
  AppendJournalEntry(layout_.AnnotationMeshJournal(), layout_.AnnotationMesh(), entry);
}

void MeshAnnotationSession::ScheduleAutosave() {
  if (setup_.autosave_ms > 0 && dirty() && !autosave_.isActive()) {
    autosave_.start(setup_.autosave_ms);
  }
}

bool MeshAnnotationSession::Save(std::string* error) {
  try {
    EnsureWritableDir(layout_.AnnotationsDir());
    const uint8_t void_id = setup_.labels.has_void() ? setup_.labels.void_id() : 255;
    // A vertex shows the label of a labelled face around it (for viewers that colour
    // vertices); a face's confidence is 1 when labelled by hand.
    std::vector<uint8_t> vertex_labels(mesh_.vertices.size(), void_id);
    std::vector<float> confidence(mesh_.faces.size(), 0.0F);
    for (size_t f = 0; f < mesh_.faces.size(); ++f) {
      if (annotation_.labels[f] == void_id) continue;
      confidence[f] = 1.0F;
      for (int k = 0; k < 3; ++k) vertex_labels[mesh_.faces[f][k]] = annotation_.labels[f];
    }
    WriteLabelledMesh(layout_.AnnotationMesh(), mesh_, annotation_.labels, vertex_labels,
                      confidence, setup_.labels, annotation_.instances);
    std::error_code ec;
    fs::remove(layout_.AnnotationMeshJournal(), ec);
    opened_from_ = layout_.AnnotationMesh();
  } catch (const Error& e) {
    const std::string message = std::string("the labelled mesh was not saved: ") + e.what();
    if (error != nullptr) *error = message;
    emit SaveFailed(QString::fromStdString(message));
    return false;
  }
  history_.SetClean();
  autosave_.stop();
  emit Saved();
  return true;
}

void MeshAnnotationSession::SetLabel(int label) {
  if (!setup_.labels.IsClass(label)) return;
  label_ = label;
}

int MeshAnnotationSession::NewInstance() {
  for (const uint32_t id : annotation_.instances) {
    instance_ = std::max(instance_, static_cast<int>(id));
  }
  return ++instance_;
}

std::vector<MeshOp> ParseMeshScript(const nlohmann::json& ops, const MeshAnnotationSession& session,
                                    const Dataset* dataset, const std::string& source) {
  if (!ops.is_array()) throw Error(source, "\"mesh\" must be an array of mesh ops");
  std::vector<MeshOp> parsed;
  for (size_t k = 0; k < ops.size(); ++k) {
    const std::string where = source + ": mesh op " + std::to_string(k);
    MeshOp op = MeshOp::FromJson(ops[k], where);
    op.Check(session.mesh().num_faces(), session.labels(), where);
    if (op.needs_view()) {
      if (dataset == nullptr) throw Error(where, "a lasso or brush needs the project's frames");
      if (op.frame < 0 || op.frame >= dataset->size()) {
        throw Error(where, "frame " + std::to_string(op.frame) + " is not one of the " +
                               std::to_string(dataset->size()) + " frames");
      }
      const cv::Size size = dataset->image_size();
      for (const cv::Point2d& p : op.points) {
        if (!(p.x >= -0.5 && p.y >= -0.5 && p.x <= size.width - 0.5 && p.y <= size.height - 0.5)) {
          throw Error(where, "point (" + std::to_string(p.x) + ", " + std::to_string(p.y) +
                                 ") is outside the " + std::to_string(size.width) + "x" +
                                 std::to_string(size.height) + " image");
        }
      }
    }
    parsed.push_back(std::move(op));
  }
  return parsed;
}

size_t RunMeshScript(const std::vector<MeshOp>& ops, MeshAnnotationSession& session,
                     const Dataset* dataset, const std::vector<Pose>& world_from_ref,
                     double max_depth_m) {
  FaceBufferOptions options;
  options.max_depth_m = max_depth_m;
  // The frames' views, made before anything runs: a fill or plane seeded at a point where the
  // frame sees no face is an error, and nothing is applied.
  std::vector<std::optional<MeshView>> views(ops.size());
  for (size_t k = 0; k < ops.size(); ++k) {
    const MeshOp& op = ops[k];
    if (!op.needs_view()) continue;
    SEMAP_CHECK(dataset != nullptr && op.frame < static_cast<int>(world_from_ref.size()));
    MeshView& view = views[k].emplace();
    view.camera = dataset->rig().left;
    view.cam_from_world = LeftCamFromWorld(*dataset, world_from_ref[op.frame]);
    FaceBuffer buffer = RenderFaceBuffer(session.mesh(), view.camera, view.cam_from_world, options);
    view.face_ids = std::move(buffer.face);
    view.depth = std::move(buffer.depth);
    if (op.picks_seed() && FaceNear(view, op.points[0]) < 0) {
      throw Error("mesh op " + std::to_string(k) + ": frame " + std::to_string(op.frame) +
                  " sees no face of the mesh near (" + std::to_string(op.points[0].x) + ", " +
                  std::to_string(op.points[0].y) + ")");
    }
  }
  size_t changed = 0;
  for (size_t k = 0; k < ops.size(); ++k) {
    changed += session.Apply(ops[k], views[k] ? &*views[k] : nullptr);
  }
  std::string error;
  if (!session.Save(&error)) throw Error(error);
  return changed;
}

}  // namespace semap::ui
