// The workspace's scene editing: the session, its mesh layer and the re-render job.
#include <QString>

#include "core/error.h"
#include "pipeline/export_stage.h"
#include "ui/workspace/mesh_coloring.h"
#include "ui/workspace/scene_edit_tool.h"
#include "ui/workspace/workspace.h"

namespace semap::ui {

void Workspace::StartSceneEdit() {
  if (!model_ || !model_->project_dir()) throw Error("open a project to edit its scene");
  SceneEditSetup setup;
  setup.project = *model_->project_dir();
  setup.labels = model_->labels();
  const std::optional<Dataset>& dataset = model_->dataset();
  if (dataset && std::filesystem::exists(dataset->root() / "synth.json")) {
    setup.synthetic = dataset->root();
  } else {
    setup.mesh = ProjectExportMesh(ProjectLayout(setup.project));
    if (!std::filesystem::exists(setup.mesh)) {
      throw Error(setup.mesh, "does not exist: the scene to edit is the project's labelled mesh");
    }
  }
  setup.dataset = dataset;
  setup.poses = model_->trajectory();
  StartSceneEdit(std::move(setup));
}

void Workspace::StartSceneEdit(SceneEditSetup setup) {
  SEMAP_CHECK(model_.has_value()) << "open a project before editing its scene";
  auto session = std::make_unique<SceneEditSession>(std::move(setup));  // throws
  StopAnnotation();
  StopMeshAnnotation();
  StopSceneEdit();
  scene_edit_ = std::move(session);
  SceneEditSession* s = scene_edit_.get();
  connect(s, &SceneEditSession::Message, this, &Workspace::Message);
  connect(s, &SceneEditSession::Changed, this, [this] {
    ShowSceneEdit();
    emit MeshChanged();
  });
  connect(s, &SceneEditSession::SelectionChanged, this, [this] {
    ShowSceneEdit();
    emit MeshColorsChanged();
  });
  ShowSceneEdit();
  SetTool(std::make_unique<SceneEditTool>(*this));
  emit MeshChanged();
  emit SceneEditChanged();
}

void Workspace::StopSceneEdit() {
  if (!scene_edit_) return;
  scene_edit_.reset();  // the edits are saved with every change
  SetTool(std::make_unique<InspectTool>(*this));
  mesh_.reset();
  LoadMesh();
  emit SceneEditChanged();
}

void Workspace::ShowSceneEdit() {
  const SceneEditSession& s = *scene_edit_;
  const std::shared_ptr<const TriangleMesh> mesh = s.mesh();
  const std::vector<Rgb> palette = LabelPalette(s.labels());
  constexpr Rgb kSelected = {255, 214, 0};
  auto layer = std::make_shared<MeshLayer>();
  layer->name = "scene (edited)";
  layer->coloring = MeshColoring::kLabel;
  layer->colors.per_face = true;
  layer->mesh = mesh;
  layer->colors.colors.reserve(mesh->num_faces());
  const uint32_t selected = s.selected().value_or(0);
  for (size_t f = 0; f < mesh->num_faces(); ++f) {
    const bool highlight = selected != 0 && mesh->face_instances[f] == selected;
    layer->colors.colors.push_back(highlight ? kSelected : palette[mesh->face_labels[f]]);
  }
  mesh_ = std::move(layer);
}

}  // namespace semap::ui
