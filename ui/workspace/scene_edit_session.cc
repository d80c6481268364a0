#include "ui/workspace/scene_edit_session.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "io/atomic_file.h"
#include "semantic3d/face_buffer.h"
#include "semantic3d/gt_export.h"
#include "semantic3d/labelled_mesh_io.h"
#include "semantic3d/semantic3d_sequence.h"
#include "synth/scene_edit.h"

namespace semap::ui {
namespace fs = std::filesystem;

namespace {

// "edit 0: unknown instance 9" -> "unknown instance 9": the viewer applies one edit at a time.
std::string WithoutIndex(const std::string& what) {
  const std::string prefix = "edit 0: ";
  return what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what;
}

}  // namespace

class SceneEditSession::EditCommand : public Command {
 public:
  EditCommand(SceneEditSession* session, SceneEdit edit, State done)
      : session_(session), edit_(std::move(edit)), done_(std::move(done)) {}
  std::string name() const override { return std::string("scene edit"); }
  void Redo() override {
    SceneEdits edits = session_->edits_;
    edits.edits.push_back(edit_);
    // The state computed when the edit was made, else one step from the current scene.
    State state = done_ ? std::move(*done_) : session_->Step(edit_);
    done_.reset();
    session_->Adopt(std::move(state), std::move(edits));
  }
  void Undo() override {
    SceneEdits edits = session_->edits_;
    edits.edits.pop_back();
    State state = session_->Replay(edits);  // before `edits` moves into Adopt
    session_->Adopt(std::move(state), std::move(edits));
  }
  std::size_t bytes() const override { return sizeof(*this); }

 private:
  SceneEditSession* session_;
  SceneEdit edit_;
  std::optional<State> done_;
};

SceneEditSession::SceneEditSession(SceneEditSetup setup, QObject* parent)
    : QObject(parent), setup_(std::move(setup)), layout_(setup_.project) {
  if (setup_.synthetic) {
    synthetic_ = SynthOptions::OfSequence(*setup_.synthetic);
    base_world_ = std::make_shared<const synth::World>(BuildSynthWorld(*synthetic_));
  } else {
    TriangleMesh mesh = ReadLabelledMesh(setup_.mesh, setup_.labels).mesh;
    LabelMeshVehicles(mesh, setup_.labels, {});
    base_mesh_ = std::make_shared<const TriangleMesh>(std::move(mesh));
  }
  SceneEdits edits;
  if (fs::exists(layout_.EditedMeshEdits())) edits = SceneEdits::Load(layout_.EditedMeshEdits());
  State state;
  try {
    state = Replay(edits);
  } catch (const Error& e) {
    throw Error(layout_.EditedMeshEdits(),
                std::string("does not apply to this scene: ") + e.what());
  }
  Adopt(std::move(state), std::move(edits));
  history_.SetClean();
}

SceneEditSession::~SceneEditSession() = default;

const MeshInstance* SceneEditSession::Find(uint32_t id) const {
  const auto it = std::lower_bound(instances_.begin(), instances_.end(), id,
                                   [](const MeshInstance& m, uint32_t i) { return m.id < i; });
  return it != instances_.end() && it->id == id ? &*it : nullptr;
}

void SceneEditSession::Select(std::optional<uint32_t> id) {
  if (id && Find(*id) == nullptr) id.reset();
  if (id == selected_) return;
  selected_ = id;
  emit SelectionChanged();
}

cv::Mat SceneEditSession::FrameFaces(int frame) const {
  if (!setup_.dataset || frame < 0 || frame >= static_cast<int>(setup_.poses.size())) return {};
  if (face_cache_.frame != frame || face_cache_.mesh != mesh_.get()) {
    FaceBufferOptions options;
    options.max_depth_m = 1e4;
    face_cache_.faces =
        RenderFaceBuffer(*mesh_, setup_.dataset->rig().left,
                         LeftCamFromWorld(*setup_.dataset, setup_.poses[frame]), options)
            .face;
    face_cache_.frame = frame;
    face_cache_.mesh = mesh_.get();
  }
  return face_cache_.faces;
}

std::optional<uint32_t> SceneEditSession::InstanceAt(int frame, cv::Point2d pixel) const {
  const cv::Mat faces = FrameFaces(frame);
  const int u = static_cast<int>(std::lround(pixel.x)), v = static_cast<int>(std::lround(pixel.y));
  if (faces.empty() || u < 0 || v < 0 || u >= faces.cols || v >= faces.rows) return std::nullopt;
  const int f = faces.at<int>(v, u);
  if (f < 0 || mesh_->face_instances[f] == 0) return std::nullopt;
  return mesh_->face_instances[f];
}

std::vector<std::vector<cv::Point>> SceneEditSession::SelectionOutline(int frame) const {
  if (!selected_) return {};
  const cv::Mat faces = FrameFaces(frame);
  if (faces.empty()) return {};
  cv::Mat mask(faces.size(), CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < faces.rows; ++v) {
    const int* row = faces.ptr<int>(v);
    uint8_t* out = mask.ptr<uint8_t>(v);
    for (int u = 0; u < faces.cols; ++u) {
      if (row[u] >= 0 && mesh_->face_instances[row[u]] == *selected_) out[u] = 255;
    }
  }
  std::vector<std::vector<cv::Point>> outline;
  cv::findContours(mask, outline, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  return outline;
}

SceneEditSession::State SceneEditSession::Edited(const synth::World* world,
                                                 const TriangleMesh* mesh,
                                                 const SceneEdits& edits) const {
  State state;
  if (synthetic_) {
    auto edited = std::make_shared<synth::World>(*world);
    state.warnings = synth::ApplySceneEdits(*edited, edits, {}).warnings;
    state.mesh = std::make_shared<const TriangleMesh>(edited->SceneMesh());
    state.world = std::move(edited);
  } else {
    auto edited = std::make_shared<TriangleMesh>(*mesh);
    state.warnings = ApplyMeshSceneEdits(*edited, edits, setup_.labels, {}).warnings;
    state.mesh = std::move(edited);
  }
  return state;
}

SceneEditSession::State SceneEditSession::Replay(const SceneEdits& edits) const {
  return Edited(base_world_.get(), base_mesh_.get(), edits);
}

SceneEditSession::State SceneEditSession::Step(const SceneEdit& edit) const {
  SceneEdits one;
  one.edits.push_back(edit);
  return Edited(world_.get(), mesh_.get(), one);
}

void SceneEditSession::Adopt(State state, SceneEdits edits) {
  mesh_ = std::move(state.mesh);
  world_ = std::move(state.world);
  edits_ = std::move(edits);
  instances_ = MeshInstancesOf(*mesh_, setup_.labels);
  SaveEdits();
  emit Changed();
  if (selected_ && Find(*selected_) == nullptr) {
    selected_.reset();
    emit SelectionChanged();
  }
}

bool SceneEditSession::Apply(const SceneEdit& edit, std::string* error) {
  State state;
  try {
    state = Step(edit);
  } catch (const Error& e) {
    if (error != nullptr) *error = WithoutIndex(e.what());
    return false;
  }
  if (error != nullptr) {
    error->clear();
    for (const std::string& w : state.warnings)
      *error += (error->empty() ? "" : "; ") + WithoutIndex(w);
  }
  const size_t before = instances_.size();
  history_.Push(std::make_unique<EditCommand>(this, edit, std::move(state)));
  if (instances_.size() > before) Select(instances_.back().id);  // the duplicate or insert
  return true;
}

void SceneEditSession::SaveEdits() {
  if (edits_.empty() && !fs::exists(layout_.EditedMeshEdits())) return;
  WriteTextFileAtomically(layout_.EditedMeshEdits(), edits_.ToJson().dump(1) + "\n");
}

std::function<SceneEditSession::ReRendered(Progress&)> SceneEditSession::ReRenderJob() const {
  if (synthetic_) {
    SynthOptions options = *synthetic_;
    options.edits.edits.insert(options.edits.edits.end(), edits_.edits.begin(), edits_.edits.end());
    const fs::path out = layout_.EditedDataset();
    return [options, out](Progress& progress) {
      const SynthSummary summary = WriteSynthSequence(options, out, progress);
      return ReRendered{out, out / "sequences" / "00" / "gt_labels", summary.BriefReport()};
    };
  }
  if (!setup_.dataset) throw Error("re-render: the project has no dataset to export into");
  const std::shared_ptr<const TriangleMesh> mesh = mesh_;
  const Dataset dataset = *setup_.dataset;
  const std::vector<Pose> poses = setup_.poses;
  const LabelSet labels = setup_.labels;
  const ProjectLayout layout = layout_;
  return [mesh, dataset, poses, labels, layout](Progress& progress) {
    WriteLabelledMesh(layout.EditedMesh(), *mesh, labels);
    std::vector<int> frames(dataset.size());
    for (int i = 0; i < dataset.size(); ++i) frames[i] = i;
    const GtExportLayout out(layout.EditedExport());
    const GtExportSummary s = ExportGroundTruth(dataset, poses, *mesh, frames, GtExportOptions{},
                                                labels, {}, out.root(), progress);
    return ReRendered{{},
                      out.root() / GtExportLayout::kFolders[0],
                      std::to_string(s.frames.size()) + " frames exported from the edited mesh"};
  };
}

}  // namespace semap::ui
