// The main window's labelling mode: the Label menu, switching the image tab, the dock and the
// keys between viewing and labelling, and asking before unsaved labels are lost.
#include <QAction>
#include <QDockWidget>
#include <QInputDialog>
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QStackedWidget>
#include <QStatusBar>
#include <QTabWidget>

#include "ui/label_panel.h"
#include "ui/label_view.h"
#include "ui/main_window.h"
#include "ui/view3d.h"

namespace semap::ui {

void MainWindow::BuildLabelMenu() {
  label_menu_ = menuBar()->addMenu("&Label");
  label_menu_->addAction("Label these &frames...", this, [this] {
    if (!workspace_->is_open()) {
      QMessageBox::information(this, "Label",
                               "Open a project, a dataset or an image folder first.");
      return;
    }
    const SceneModel& model = workspace_->model();
    QString labelset;
    if (!model.dataset() || !model.dataset()->gt_label_set()) {
      const QStringList sets = {"road13", "camvid11", "kitti10", "object4"};
      bool ok = false;
      labelset =
          QInputDialog::getItem(this, "Label set", "Classes to label with", sets, 0, false, &ok);
      if (!ok) return;
    }
    const QString from =
        QInputDialog::getItem(this, "Start from", "Frames without labels start from",
                              {"prediction", "gt", "empty"}, 0, false);
    if (from.isEmpty()) return;
    try {
      StartLabelling(MakeAnnotationSetup(model.project_dir().value_or(model.source()),
                                         labelset.toStdString(), from.toStdString(), {}));
    } catch (const std::exception& e) {
      QMessageBox::warning(this, "Cannot label", QString::fromStdString(e.what()));
    }
  });
  QAction* stop =
      label_menu_->addAction("&Stop labelling", this, [this] { workspace_->StopAnnotation(); });
  label_menu_->addSeparator();
  const auto session_action = [this](const QString& name, const QKeySequence& key,
                                     const std::function<void(AnnotationSession&)>& act) {
    QAction* action = label_menu_->addAction(name, this, [this, act] {
      if (AnnotationSession* s = workspace_->annotation()) act(*s);
    });
    action->setShortcut(key);
    return action;
  };
  session_action("&Undo", QKeySequence::Undo, [](AnnotationSession& s) { s.Undo(); });
  session_action("&Redo", QKeySequence("Ctrl+Shift+Z"), [](AnnotationSession& s) { s.Redo(); });
  session_action("&Save frame", QKeySequence::Save, [](AnnotationSession& s) { s.Save(); });
  session_action("Frame &done", QKeySequence(Qt::Key_D), [](AnnotationSession& s) {
    s.SetStatus(s.index(), s.status(s.index()) == FrameStatus::kDone ? FrameStatus::kInProgress
                                                                     : FrameStatus::kDone);
  });
  session_action("&Next unfinished frame", QKeySequence("Ctrl+N"), [this](AnnotationSession& s) {
    const int next = s.NextUnfinished(s.index());
    if (next < 0) {
      Report("every frame is done");
    } else {
      ShowFrame(next);
    }
  });
  session_action(
      "&Pre-label the neighbours through the 3D model", QKeySequence(), [this](AnnotationSession&) {
        bool ok = false;
        const int radius = QInputDialog::getInt(
            this, "Pre-label the neighbours",
            "Frames on each side that get this frame's labels, lifted onto the fused "
            "mesh (only frames without labels)",
            10, 1, 200, 1, &ok);
        if (!ok) return;
        try {
          const int done = workspace_->PrelabelNeighbours(radius);
          Report(QString("pre-labelled %1 frames from this one").arg(done));
        } catch (const std::exception& e) {
          QMessageBox::warning(this, "Cannot pre-label", QString::fromStdString(e.what()));
        }
      });
  session_action("New &instance", QKeySequence(Qt::Key_N), [this](AnnotationSession& s) {
    Report(QString("new instance %1").arg(s.NewInstance()));
  });
  session_action("Keyboard &help (F1)", QKeySequence(),
                 [this](AnnotationSession&) { label_view_->ShowHelp(!label_view_->help_shown()); });
  // The palette's hotkeys: 1-9 then 0 for the tenth class.
  for (int id = 0; id < 10; ++id) {
    QAction* action = new QAction(this);
    action->setShortcut(QKeySequence(id < 9 ? Qt::Key_1 + id : Qt::Key_0));
    connect(action, &QAction::triggered, this, [this, id] {
      if (AnnotationSession* s = workspace_->annotation()) s->SetLabel(id);
      if (MeshAnnotationSession* s = workspace_->mesh_annotation()) {
        s->SetLabel(id);
        if (s->labels().IsClass(id))
          Report(QString::fromStdString("class " + s->labels().at(id).name));
      }
    });
    action->setEnabled(false);
    addAction(action);
    class_actions_.push_back(action);
  }
  const QList<QAction*> frame_actions = label_menu_->actions();
  for (QAction* a : frame_actions) {
    if (a != frame_actions.front()) a->setEnabled(false);
  }
  (void)stop;
  BuildMeshLabelMenu();
}

bool MainWindow::StartLabelling(AnnotationSetup setup) {
  try {
    workspace_->StartAnnotation(std::move(setup));
  } catch (const std::exception& e) {
    QMessageBox::warning(this, "Cannot label", QString::fromStdString(e.what()));
    return false;
  }
  return true;
}

void MainWindow::OnAnnotationChanged() {
  AnnotationSession* session = workspace_->annotation();
  const bool labelling = session != nullptr;
  auto* stack = findChild<QStackedWidget*>("image_stack");
  stack->setCurrentIndex(labelling ? 1 : 0);
  label_dock_->setVisible(labelling);
  // Labelling wants the image large: the 3D view and the legend (the palette replaces it) make
  // room, and come back when labelling stops.
  view3d_->setVisible(!labelling);
  legend_dock_->setVisible(!labelling);
  if (labelling) {
    tabs_->setCurrentIndex(0);
    label_view_->setFocus();
  }
  // While labelling, 1-9 and 0 pick classes and N starts an instance: the layers keep Alt+N.
  for (int i = 0; i < kNumSceneLayers; ++i) {
    layer_actions_[i]->setShortcut(labelling ? QKeySequence(Qt::ALT | (Qt::Key_1 + i))
                                             : QKeySequence(Qt::Key_1 + i));
  }
  for (QAction* a : class_actions_) a->setEnabled(labelling);
  for (QAction* a : label_menu_->actions()) {
    if (a != label_menu_->actions().front() && !mesh_actions_.contains(a) &&
        a->property("mesh_entry").isNull()) {
      a->setEnabled(labelling);
    }
  }
  if (!labelling) return;
  connect(session, &AnnotationSession::SaveFailed, this, [this](const QString& why) {
    Report("the labels are NOT saved (they stay in memory and in the journal): " + why);
    log_->appendPlainText("save failed: " + why);
  });
  connect(session, &AnnotationSession::Saved, this, [this, session](int index) {
    statusBar()->showMessage(
        QString("saved %1").arg(QString::fromStdString(session->frame_info(index).stem)), 3000);
  });
  connect(session, &AnnotationSession::Recovered, this, [this, session](int index, int ops) {
    Report(QString("recovered %1 unsaved operations of frame %2 from its journal")
               .arg(ops)
               .arg(QString::fromStdString(session->frame_info(index).stem)));
  });
  Report(QString("labelling %1 frames with %2 into %3")
             .arg(session->num_frames())
             .arg(QString::fromStdString(session->labels().name()),
                  QString::fromStdString(session->store().layout().AnnotationsDir().string())));
}

bool MainWindow::ConfirmUnsavedLabels() {
  AnnotationSession* s = workspace_->annotation();
  if (s == nullptr || !s->dirty()) return true;
  const auto answer = QMessageBox::question(
      this, "Unsaved labels",
      QString("Frame %1 has unsaved labels. Save them?")
          .arg(QString::fromStdString(s->frame_info(s->index()).stem)),
      QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, QMessageBox::Save);
  if (answer == QMessageBox::Cancel) return false;
  if (answer == QMessageBox::Save) {
    std::string error;
    if (!s->Save(&error)) {
      QMessageBox::warning(this, "Cannot save", QString::fromStdString(error));
      return false;
    }
  } else {
    s->DiscardChanges();
  }
  return true;
}

}  // namespace semap::ui
