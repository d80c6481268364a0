// The main window's scene editing: Scene > Edit the scene, its actions and keys, the re-render
// with its progress, and the before/after comparison.
#include <QAction>
#include <QDialog>
#include <QHBoxLayout>
#include <QLabel>
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>
#include <QProgressBar>
#include <QPushButton>
#include <QStatusBar>
#include <QVBoxLayout>
#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "io/image_io.h"
#include "io/label_image.h"
#include "semantic3d/gt_export.h"
#include "synth/scene_edit.h"
#include "ui/image_view.h"
#include "ui/main_window.h"
#include "ui/view3d.h"
#include "ui/workspace/scene_edit_tool.h"
#include "ui/workspace/stage_runner.h"

namespace semap::ui {
namespace {

constexpr char kGroundTruthJob[] = "ground truth";

QImage ColourImage(const std::filesystem::path& labels_png, const LabelSet& labels) {
  if (!std::filesystem::exists(labels_png)) return {};
  cv::Mat rgb;
  cv::cvtColor(ColorizeLabels(ReadImage(labels_png), labels), rgb, cv::COLOR_BGR2RGB);
  return QImage(rgb.data, rgb.cols, rgb.rows, static_cast<int>(rgb.step), QImage::Format_RGB888)
      .copy();
}

}  // namespace

void MainWindow::BuildSceneEditMenu() {
  QMenu* menu = menuBar()->addMenu("&Scene");
  QAction* start = menu->addAction("&Edit the scene", this, [this] { StartSceneEditing(); });
  start->setToolTip(
      "Move, turn, delete, duplicate and insert vehicles (a synthetic street's, or the labelled "
      "mesh's), each edit undoable and saved in PROJECT/scene_edits/edits.json; then re-render "
      "the ground truth");
  const auto action = [this, menu](const QString& name, const QKeySequence& key, const QString& tip,
                                   const std::function<void()>& act) {
    QAction* a = menu->addAction(name, this, act);
    a->setShortcut(key);
    a->setToolTip(tip);
    a->setEnabled(false);
    scene_actions_.push_back(a);
    return a;
  };
  action("Stop editing the scene", QKeySequence(), "The edits stay saved in the project",
         [this] { workspace_->StopSceneEdit(); });
  action("&Duplicate the selection", QKeySequence("Ctrl+D"),
         "A copy of the selected vehicle beside it (along its length), with a new id", [this] {
           SceneEditSession* s = workspace_->scene_edit();
           const MeshInstance* m = s && s->selected() ? s->Find(*s->selected()) : nullptr;
           if (m == nullptr) return Report("select a vehicle first: click it");
           SceneEdit edit;
           edit.op = SceneEdit::Op::kDuplicate;
           edit.instance = m->id;
           const Eigen::Vector3d size = m->hi - m->lo;
           edit.translate = size.z() >= size.x() ? Eigen::Vector3d(0, 0, size.z() + 1.0)
                                                 : Eigen::Vector3d(size.x() + 1.0, 0, 0);
           std::string message;
           const bool done = s->Apply(edit, &message);
           Report(done ? QString("duplicate: instance %1 %2")
                             .arg(*s->selected())
                             .arg(QString::fromStdString(message))
                       : QString::fromStdString(message));
         });
  QMenu* insert = menu->addMenu("&Insert a vehicle at the clicked point");
  for (const std::string& model : synth::VehicleModelNames()) {
    QAction* a = insert->addAction(QString::fromStdString(model), this, [this, model] {
      SceneEditSession* s = workspace_->scene_edit();
      const auto* tool = dynamic_cast<const SceneEditTool*>(&workspace_->tool());
      if (s == nullptr || tool == nullptr) return;
      if (!tool->ground_point()) return Report("click the ground where the vehicle goes first");
      SceneEdit edit;
      edit.op = SceneEdit::Op::kInsert;
      edit.model = model;
      edit.color = Eigen::Vector3d(40, 60, 160);
      edit.position = *tool->ground_point();
      std::string message;
      Report(s->Apply(edit, &message) ? QString("inserted a %1: instance %2")
                                            .arg(QString::fromStdString(model))
                                            .arg(s->selected().value_or(0))
                                      : QString::fromStdString(message));
    });
    a->setToolTip("A synthetic street's vehicle library; a reconstructed scene has none");
    if (model == "sedan") a->setShortcut(QKeySequence("Ctrl+I"));
    scene_actions_.push_back(a);
    a->setEnabled(false);
  }
  action("Undo (scene)", QKeySequence::Undo, "Undo the last scene edit", [this] {
    if (SceneEditSession* s = workspace_->scene_edit()) s->Undo();
  });
  action("Redo (scene)", QKeySequence("Ctrl+Shift+Z"), "Redo the scene edit undone last", [this] {
    if (SceneEditSession* s = workspace_->scene_edit()) s->Redo();
  });
  action("&Re-render the ground truth", QKeySequence("Ctrl+Shift+G"),
         "Write the edited scene's labels, instances and depth for every frame in the "
         "background (Cancel stops it), then show a frame before and after",
         [this] {
           try {
             workspace_->ReRenderGroundTruth();
             progress_bar_->setVisible(true);
             cancel_button_->setVisible(true);
           } catch (const std::exception& e) {
             QMessageBox::warning(this, "Cannot re-render", e.what());
           }
         });
  connect(workspace_, &Workspace::SceneEditChanged, this, &MainWindow::OnSceneEditChanged);
  connect(workspace_, &Workspace::SceneReRendered, this, &MainWindow::ShowBeforeAfter);
  connect(workspace_, &Workspace::LoadProgress, this,
          [this](const QString& what, qint64 done, qint64 total) {
            if (what != kGroundTruthJob || total <= 0) return;
            progress_bar_->setFormat("ground truth: %v/%m");
            progress_bar_->setRange(0, static_cast<int>(total));
            progress_bar_->setValue(static_cast<int>(done));
          });
  connect(workspace_, &Workspace::LoadFinished, this, [this](const QString& what) {
    if (what != kGroundTruthJob || (runner_ != nullptr && runner_->running())) return;
    progress_bar_->setVisible(false);
    cancel_button_->setVisible(false);
  });
  connect(cancel_button_, &QPushButton::clicked, workspace_, [this] {
    if (runner_ == nullptr || !runner_->running()) workspace_->CancelLoads();
  });
}

bool MainWindow::StartSceneEditing() {
  try {
    workspace_->StartSceneEdit();
  } catch (const std::exception& e) {
    QMessageBox::warning(this, "Cannot edit the scene", QString::fromStdString(e.what()));
    return false;
  }
  return true;
}

void MainWindow::OnSceneEditChanged() {
  SceneEditSession* session = workspace_->scene_edit();
  for (QAction* a : scene_actions_) a->setEnabled(session != nullptr);
  if (session == nullptr) {
    Report("scene editing stopped");
    return;
  }
  // The image view outlines the selection.
  connect(session, &SceneEditSession::SelectionChanged, image_view_, qOverload<>(&QWidget::update));
  connect(session, &SceneEditSession::Changed, image_view_, qOverload<>(&QWidget::update));
  image_view_->update();
  view3d_->setFocus();
  Report(QString("editing the %1 scene: %2 instances, %3 edits so far; click a vehicle, arrows "
                 "move it (Shift: 1 m), R turns it (Shift+R the other way), Delete removes it, "
                 "Ctrl+D duplicates, Ctrl+I inserts a sedan at the clicked ground, Ctrl+Shift+G "
                 "re-renders")
             .arg(session->synthetic() ? "synthetic" : "reconstructed")
             .arg(session->instances().size())
             .arg(session->edits().edits.size()));
}

void MainWindow::ShowBeforeAfter(const QString& labels_dir, const QString& dataset,
                                 const QString& summary) {
  Report("re-rendered: " + summary);
  const SceneEditSession* session = workspace_->scene_edit();
  if (session == nullptr || !workspace_->is_open()) return;
  const SceneModel& model = workspace_->model();
  const int frame = workspace_->current_frame();
  const std::string stem = model.FrameStem(frame);
  // Before: the dataset's ground truth (a synthetic street), else the project's export.
  std::filesystem::path before;
  if (session->synthetic() && model.dataset()) {
    if (const auto& gt = model.dataset()->frames()[frame].gt_labels) before = *gt;
  } else {
    before = GtExportLayout(session->layout().StageDir(stage_names::kExport)).Labels(frame);
  }
  const std::filesystem::path after = labels_dir.toStdString() + "/" + stem + ".png";
  auto* dialog = new QDialog(this);
  dialog->setObjectName("before_after");
  dialog->setWindowTitle(QString("Frame %1 before and after the scene edits").arg(frame));
  dialog->setAttribute(Qt::WA_DeleteOnClose);
  auto* images = new QHBoxLayout;
  for (const auto& [name, file] : {std::pair{"before", before}, std::pair{"after", after}}) {
    auto* column = new QVBoxLayout;
    auto* title = new QLabel(QString("%1: %2").arg(name, QString::fromStdString(file.string())));
    title->setWordWrap(true);
    auto* picture = new QLabel;
    const QImage image = ColourImage(file, session->labels());
    if (image.isNull()) {
      picture->setText("no labels there");
    } else {
      picture->setPixmap(QPixmap::fromImage(
          image.scaledToWidth(std::min(image.width(), 640), Qt::SmoothTransformation)));
    }
    column->addWidget(title);
    column->addWidget(picture);
    images->addLayout(column);
  }
  auto* layout = new QVBoxLayout(dialog);
  layout->addLayout(images);
  layout->addWidget(new QLabel(summary));
  auto* buttons = new QHBoxLayout;
  if (!dataset.isEmpty()) {  // a synthetic scene: its edited dataset can be opened
    auto* open = new QPushButton("Open the edited dataset");
    open->setObjectName("open_edited");
    open->setToolTip(dataset);
    connect(open, &QPushButton::clicked, this, [this, dialog, dataset] {
      dialog->accept();
      OpenPath(dataset);
    });
    buttons->addWidget(open);
  }
  auto* close = new QPushButton("Close");
  connect(close, &QPushButton::clicked, dialog, &QDialog::accept);
  buttons->addWidget(close);
  layout->addLayout(buttons);
  dialog->show();
}

}  // namespace semap::ui
