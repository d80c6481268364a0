// The main window's 3D labelling mode: Label > Label the 3D model, its tools' actions and keys,
// and switching the keys between viewing and labelling the mesh.
#include <QAction>
#include <QActionGroup>
#include <QMenu>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QStatusBar>
#include <set>

#include "ui/main_window.h"
#include "ui/view3d.h"

namespace semap::ui {

void MainWindow::BuildMeshLabelMenu() {
  label_menu_->addSeparator();
  QAction* start =
      label_menu_->addAction("Label the &3D model", this, [this] { StartMeshLabelling(); });
  start->setProperty("mesh_entry", true);
  start->setToolTip(
      "Label the project's mesh face by face in the 3D view (its labelled mesh, else its fused "
      "mesh), kept in annotations/mesh_labels.ply; semap export-gt then gives every frame");
  const auto mesh_action = [this](const QString& name, const QKeySequence& key, const QString& tip,
                                  const std::function<void()>& act) {
    QAction* action = label_menu_->addAction(name, this, act);
    action->setShortcut(key);
    action->setToolTip(tip);
    action->setEnabled(false);
    mesh_actions_.push_back(action);
    return action;
  };
  mesh_action("Stop labelling the 3D model", QKeySequence(), "Save the labelled mesh and stop",
              [this] { workspace_->StopMeshAnnotation(); });
  auto* tools = new QActionGroup(this);
  using Mode = MeshToolSettings::Mode;
  const struct {
    const char* name;
    Qt::Key key;
    Mode mode;
    const char* tip;
  } kTools[] = {
      {"3D &brush", Qt::Key_B, Mode::kBrush,
       "Paint the faces seen under the circle while dragging ([ ] resize it)"},
      {"3D &lasso", Qt::Key_P, Mode::kLasso, "Drag an outline: the faces seen inside it"},
      {"3D &fill", Qt::Key_F, Mode::kFill, "Click: the connected faces of the clicked label"},
      {"3D &grow on plane", Qt::Key_G, Mode::kPlane,
       "Click a road or facade face: the connected faces on its plane (10 degrees, 0.1 m)"},
      {"3D b&ox", Qt::Key_O, Mode::kBox,
       "Drag across the ground from corner to corner: the faces in the world box standing on "
       "it, 2.5 m high ([ ] change the height; Shift: the ground too)"},
      {"3D &eyedropper", Qt::Key_I, Mode::kEyedropper, "Click: take the face's class"}};
  for (const auto& tool : kTools) {
    QAction* action = mesh_action(tool.name, QKeySequence(tool.key), tool.tip, [this, tool] {
      workspace_->mesh_tools().mode = tool.mode;
      Report(QString("3D tool: %1").arg(MeshToolModeName(tool.mode)));
    });
    action->setCheckable(true);
    action->setChecked(tool.mode == Mode::kBrush);
    tools->addAction(action);
  }
  QAction* through =
      mesh_action("3D tools take &hidden faces too", QKeySequence(Qt::Key_H),
                  "Brush and lasso also take the faces behind the visible ones", [this] {
                    MeshToolSettings& s = workspace_->mesh_tools();
                    s.through = !s.through;
                    Report(s.through ? "3D brush and lasso: hidden faces too"
                                     : "3D brush and lasso: visible faces");
                  });
  through->setCheckable(true);
  const auto session_action = [this, &mesh_action](
                                  const QString& name, const QKeySequence& key, const QString& tip,
                                  const std::function<void(MeshAnnotationSession&)>& act) {
    return mesh_action(name, key, tip, [this, act] {
      if (MeshAnnotationSession* s = workspace_->mesh_annotation()) act(*s);
    });
  };
  session_action("Hide the current class (3D)", QKeySequence(Qt::Key_X),
                 "Stop drawing the current class (or draw it again); the 3D tools do not take "
                 "what is hidden, so they reach what it covered",
                 [this](MeshAnnotationSession& s) {
                   std::set<int> hidden = workspace_->mesh_tools().hidden_classes;
                   const bool hide = hidden.insert(s.label()).second;
                   if (!hide) hidden.erase(s.label());
                   workspace_->SetHiddenClasses(hidden);
                   Report(QString::fromStdString((hide ? "hidden: " : "shown again: ") +
                                                 s.labels().at(s.label()).name));
                 });
  session_action("Show every class (3D)", QKeySequence("Shift+X"), "Draw the hidden classes again",
                 [this](MeshAnnotationSession&) {
                   workspace_->SetHiddenClasses({});
                   Report("every class shown");
                 });
  session_action("Undo (3D)", QKeySequence::Undo, "Undo the last 3D edit",
                 [](MeshAnnotationSession& s) { s.Undo(); });
  session_action("Redo (3D)", QKeySequence("Ctrl+Shift+Z"), "Redo the 3D edit undone last",
                 [](MeshAnnotationSession& s) { s.Redo(); });
  session_action("Save the labelled mesh", QKeySequence::Save,
                 "Write annotations/mesh_labels.ply now (it is also saved 30 s after a change)",
                 [this](MeshAnnotationSession& s) {
                   std::string error;
                   if (!s.Save(&error)) QMessageBox::warning(this, "Cannot save", error.c_str());
                 });
  session_action("New 3D &instance", QKeySequence(Qt::Key_N),
                 "The next faces of a countable class get a new instance id",
                 [this](MeshAnnotationSession& s) {
                   Report(QString("new instance %1").arg(s.NewInstance()));
                 });
  session_action("Instances from connected parts", QKeySequence(),
                 "Every connected part of the current class gets its own instance id",
                 [this](MeshAnnotationSession& s) {
                   MeshOp op;
                   op.kind = MeshOp::Kind::kInstances;
                   op.label = s.label();
                   Report(QString("instances: %1 faces renumbered").arg(s.Apply(op)));
                 });
}

bool MainWindow::StartMeshLabelling(const std::string& mesh, const std::string& labelset) {
  if (!workspace_->is_open() || !workspace_->model().project_dir()) {
    QMessageBox::information(this, "Label the 3D model", "Open a project with a mesh first.");
    return false;
  }
  const SceneModel& model = workspace_->model();
  try {
    const ProjectLayout layout(*model.project_dir());
    MeshAnnotationSetup setup;
    setup.project = layout.dir();
    setup.labels = labelset.empty() ? model.labels() : LabelSet::Load(labelset);
    if (!std::filesystem::exists(layout.AnnotationMesh())) {
      setup.source = MeshToLabel(layout, model.dataset() ? &*model.dataset() : nullptr, mesh);
    }
    workspace_->StartMeshAnnotation(std::move(setup));
  } catch (const std::exception& e) {
    QMessageBox::warning(this, "Cannot label the 3D model", QString::fromStdString(e.what()));
    return false;
  }
  return true;
}

void MainWindow::OnMeshAnnotationChanged() {
  MeshAnnotationSession* session = workspace_->mesh_annotation();
  const bool labelling = session != nullptr;
  for (QAction* a : mesh_actions_) a->setEnabled(labelling);
  for (QAction* a : class_actions_) a->setEnabled(labelling || workspace_->annotation() != nullptr);
  // 1-9 and 0 pick classes: the layers keep Alt+N.
  for (int i = 0; i < kNumSceneLayers; ++i) {
    layer_actions_[i]->setShortcut(labelling ? QKeySequence(Qt::ALT | (Qt::Key_1 + i))
                                             : QKeySequence(Qt::Key_1 + i));
  }
  if (!labelling) {
    Report("3D labelling stopped");
    return;
  }
  view3d_->setFocus();
  connect(session, &MeshAnnotationSession::SaveFailed, this, [this](const QString& why) {
    Report("the labelled mesh is NOT saved (it stays in memory and in the journal): " + why);
    log_->appendPlainText("save failed: " + why);
  });
  connect(session, &MeshAnnotationSession::Saved, this,
          [this] { statusBar()->showMessage("saved the labelled mesh", 3000); });
  Report(
      QString(
          "labelling %1 faces of %2 with %3 into %4; B brush, P lasso, F fill, G plane, "
          "O box, I eyedropper, H hidden faces too, X hide the class, 1-9 0 classes, Ctrl + left "
          "drag turns the view")
          .arg(session->mesh().num_faces())
          .arg(QString::fromStdString(session->opened_from().filename().string()),
               QString::fromStdString(session->labels().name()),
               QString::fromStdString(session->layout().AnnotationMesh().string())));
}

}  // namespace semap::ui
