#include "ui/main_window.h"

#include <QAction>
#include <QActionGroup>
#include <QApplication>
#include <QCheckBox>
#include <QCloseEvent>
#include <QComboBox>
#include <QDockWidget>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QElapsedTimer>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QSettings>
#include <QSlider>
#include <QSpinBox>
#include <QSplitter>
#include <QStackedWidget>
#include <QStandardItemModel>
#include <QStatusBar>
#include <QTabWidget>
#include <QTimer>
#include <QToolBar>
#include <QVBoxLayout>
#include <QWindow>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "io/image_io.h"
#include "pipeline/default_pipeline.h"
#include "ui/charts_panel.h"
#include "ui/image_view.h"
#include "ui/label_panel.h"
#include "ui/label_view.h"
#include "ui/legend.h"
#include "ui/map_view.h"
#include "ui/run_dialog.h"
#include "ui/view3d.h"
#include "ui/workspace/mesh_coloring.h"
#include "ui/workspace/stage_runner.h"
#include "ui/workspace/view_camera.h"

namespace semap::ui {

namespace {

template <class E, std::size_t N>
QComboBox* NamesCombo(const json::Names<E, N>& names, E current) {
  auto* combo = new QComboBox;
  for (const QString& name : QString::fromStdString(names.Choices()).split(" | ")) {
    combo->addItem(name);
  }
  combo->setCurrentText(names.Name(current));
  return combo;
}

template <class E, std::size_t N>
E ComboValue(const QComboBox* combo, const json::Names<E, N>& names, E fallback) {
  return names.Find(combo->currentText().toStdString()).value_or(fallback);
}

}  // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
  setWindowTitle("Semap viewer");
  setAcceptDrops(true);
  QSettings store("semap", "viewer");
  settings_ = ViewSettings::Load(store);
  workspace_ = new Workspace(this);
  workspace_->SetView(settings_.ToViewState());
  runner_ = new StageRunner(this);
  BuildViews();
  BuildDocks();
  BuildMenus();
  ConnectWorkspace();
  SyncViewControls();
  if (!restoreGeometry(settings_.window_geometry)) resize(1600, 950);
  restoreState(settings_.window_state);
  statusBar()->showMessage("File > Open a project folder or dataset, or drop one here");
}

MainWindow::~MainWindow() {
  // The session saves on its way out and says so to the window: while the window is whole.
  workspace_->StopAnnotation();
}

bool MainWindow::Loading() const { return workspace_->loading(); }

QWidget* MainWindow::view3d() const { return view3d_; }

ViewCamera MainWindow::camera() const { return view3d_->scene().GetCamera(); }

void MainWindow::ChangeView(const std::function<void(ViewState&)>& change) {
  ViewState view = workspace_->view();
  change(view);
  workspace_->SetView(view);
}

void MainWindow::BuildViews() {
  view3d_ = new View3D(*workspace_);

  // Image view with its controls above it.
  image_view_ = new ImageView(*workspace_);
  const ImageViewOptions& image = workspace_->view().image;
  side_combo_ = NamesCombo(kImageSideNames, image.side);
  overlay_combo_ = NamesCombo(kImageOverlayNames, image.overlay);
  source_combo_ = NamesCombo(kOverlaySourceNames, image.source);
  side_combo_->setToolTip("the left or the right camera's image");
  overlay_combo_->setToolTip("what is drawn over the image: labels, depth or nothing");
  source_combo_->setToolTip("overlay from the ground truth or the prediction");
  opacity_slider_ = new QSlider(Qt::Horizontal);
  opacity_slider_->setRange(0, 100);
  opacity_slider_->setToolTip("overlay opacity");
  side_by_side_check_ = new QCheckBox("gt vs prediction");
  side_by_side_check_->setToolTip(
      "ground truth and prediction side by side, with the map of where they differ");
  for (QComboBox* combo : {side_combo_, overlay_combo_, source_combo_}) {
    connect(combo, &QComboBox::currentTextChanged, this, [this] {
      ChangeView([this](ViewState& v) {
        v.image.side = ComboValue(side_combo_, kImageSideNames, v.image.side);
        v.image.overlay = ComboValue(overlay_combo_, kImageOverlayNames, v.image.overlay);
        v.image.source = ComboValue(source_combo_, kOverlaySourceNames, v.image.source);
      });
    });
  }
  connect(opacity_slider_, &QSlider::valueChanged, this, [this](int value) {
    ChangeView([value](ViewState& v) { v.image.opacity = value / 100.0; });
  });
  connect(side_by_side_check_, &QCheckBox::toggled, this,
          [this](bool on) { ChangeView([on](ViewState& v) { v.image.side_by_side = on; }); });
  auto* controls = new QHBoxLayout;
  controls->addWidget(side_combo_);
  controls->addWidget(new QLabel("overlay"));
  controls->addWidget(overlay_combo_);
  controls->addWidget(source_combo_);
  controls->addWidget(new QLabel("opacity"));
  controls->addWidget(opacity_slider_, 1);
  controls->addWidget(side_by_side_check_);
  image_panel_ = new QWidget;
  auto* image_layout = new QVBoxLayout(image_panel_);
  image_layout->setContentsMargins(0, 0, 0, 0);
  image_layout->addLayout(controls);
  image_layout->addWidget(image_view_, 1);
  label_view_ = new LabelView(*workspace_);
  auto* image_stack = new QStackedWidget;
  image_stack->setObjectName("image_stack");
  image_stack->addWidget(image_panel_);
  image_stack->addWidget(label_view_);

  map_view_ = new MapView(*workspace_);
  tabs_ = new QTabWidget;
  tabs_->addTab(image_stack, "Image");
  tabs_->addTab(map_view_, "Overhead");

  // A usable window at its smallest: the 3D view and the image keep a working size, the
  // image controls stay on screen.
  view3d_->setMinimumSize(240, 180);
  image_view_->setMinimumHeight(120);
  opacity_slider_->setMinimumWidth(60);
  auto* splitter = new QSplitter(Qt::Vertical);
  splitter->setObjectName("views");
  splitter->setChildrenCollapsible(false);
  splitter->addWidget(view3d_);
  splitter->addWidget(tabs_);
  // Half the height for the image: a 1241x376 KITTI frame across a 1400-pixel window is
  // about 330 pixels high, which the image tab then shows whole.
  splitter->setStretchFactor(0, 1);
  splitter->setStretchFactor(1, 1);
  splitter->setSizes({1, 1});

  // Timeline under the views.
  timeline_ = new QSlider(Qt::Horizontal);
  timeline_->setRange(0, 0);
  frame_spin_ = new QSpinBox;
  frame_spin_->setRange(0, 0);
  timeline_->setToolTip("the frame shown: Left and Right step, Space plays");
  frame_spin_->setToolTip("the frame shown");
  connect(timeline_, &QSlider::valueChanged, this, [this](int frame) { ShowFrame(frame); });
  connect(frame_spin_, qOverload<int>(&QSpinBox::valueChanged), this,
          [this](int frame) { ShowFrame(frame); });
  play_timer_ = new QTimer(this);
  play_timer_->setInterval(100);
  connect(play_timer_, &QTimer::timeout, this, [this] {
    const int next = workspace_->current_frame() + 1;
    if (!workspace_->is_open() || next >= workspace_->model().num_frames()) {
      play_action_->setChecked(false);
      return;
    }
    ShowFrame(next);
  });
  auto* timeline_row = new QHBoxLayout;
  auto* play_button = new QToolBar;
  play_action_ = play_button->addAction("Play");
  play_action_->setCheckable(true);
  play_action_->setShortcut(Qt::Key_Space);
  play_action_->setToolTip("play the frames (Space)");
  connect(play_action_, &QAction::toggled, this,
          [this](bool on) { on ? play_timer_->start() : play_timer_->stop(); });
  timeline_row->addWidget(play_button);
  timeline_row->addWidget(new QLabel("frame"));
  timeline_row->addWidget(frame_spin_);
  timeline_row->addWidget(timeline_, 1);

  status_strip_ = new StatusStrip(*workspace_);
  auto* central = new QWidget;
  auto* layout = new QVBoxLayout(central);
  layout->addWidget(splitter, 1);
  layout->addLayout(timeline_row);
  layout->addWidget(status_strip_);
  setCentralWidget(central);
}

void MainWindow::BuildDocks() {
  // Legend and the pick readout.
  auto* legend_panel = new QWidget;
  auto* legend_layout = new QVBoxLayout(legend_panel);
  mesh_combo_ = new QComboBox;
  coloring_combo_ = new QComboBox;
  coloring_combo_->addItems({"label", "rgb", "height", "confidence"});
  mesh_combo_->setToolTip("the mesh shown: a stage's output or the synthetic world");
  coloring_combo_->setToolTip("how the mesh is coloured (greyed: this mesh has no such colours)");
  connect(mesh_combo_, &QComboBox::currentTextChanged, this, [this](const QString& name) {
    ChangeView([name](ViewState& v) { v.mesh = name.toStdString(); });
  });
  connect(coloring_combo_, &QComboBox::currentTextChanged, this, [this](const QString& name) {
    ChangeView([name](ViewState& v) { v.coloring = ParseMeshColoring(name.toStdString()); });
  });
  auto* form = new QFormLayout;
  form->addRow("mesh", mesh_combo_);
  form->addRow("colour by", coloring_combo_);
  octree_level_spin_ = new QSpinBox;
  octree_level_spin_->setRange(1, 16);
  octree_level_spin_->setToolTip("finest octree level drawn (16: the leaves); Enter applies it");
  // Typing "12" must not build level 1 on the way (issue 23 B1): the level applies on Enter,
  // the arrows or leaving the box, and Enter hands the keys back to the views so that the
  // layer shortcuts (1-5) work again.
  octree_level_spin_->setKeyboardTracking(false);
  connect(octree_level_spin_->findChild<QLineEdit*>(), &QLineEdit::returnPressed, this,
          [this] { view3d_->setFocus(); });
  octree_free_check_ = new QCheckBox("free space");
  octree_coloring_combo_ = new QComboBox;
  octree_coloring_combo_->addItems({"label", "confidence"});
  octree_free_check_->setToolTip("also draw the octree's free space, translucent");
  octree_coloring_combo_->setToolTip("octree cells by class, or by the probability of their class");
  connect(octree_level_spin_, qOverload<int>(&QSpinBox::valueChanged), this,
          [this](int level) { ChangeView([level](ViewState& v) { v.octree.max_level = level; }); });
  connect(octree_free_check_, &QCheckBox::toggled, this,
          [this](bool on) { ChangeView([on](ViewState& v) { v.octree.show_free = on; }); });
  connect(octree_coloring_combo_, &QComboBox::currentTextChanged, this, [this](const QString& c) {
    ChangeView([c](ViewState& v) { v.octree_by_confidence = c == "confidence"; });
  });
  form->addRow("octree level", octree_level_spin_);
  form->addRow("octree colour", octree_coloring_combo_);
  form->addRow("", octree_free_check_);
  legend_layout->addLayout(form);
  legend_ = new Legend;
  legend_layout->addWidget(legend_, 1);
  pick_label_ = new QLabel("click the mesh or the image to inspect it");
  pick_label_->setWordWrap(true);
  pick_label_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  legend_layout->addWidget(pick_label_);
  legend_dock_ = new QDockWidget("Legend", this);
  legend_dock_->setObjectName("legend");
  legend_dock_->setWidget(legend_panel);
  addDockWidget(Qt::LeftDockWidgetArea, legend_dock_);

  // The labelling tools, palette and settings: shown while labelling.
  label_panel_ = new LabelPanel(*workspace_, *label_view_);
  label_dock_ = new QDockWidget("Labels", this);
  label_dock_->setObjectName("labels");
  label_dock_->setWidget(label_panel_);
  addDockWidget(Qt::RightDockWidgetArea, label_dock_);
  label_dock_->setVisible(false);

  // The project report's charts, following the timeline: hidden until asked for (View menu).
  auto* charts_dock = new QDockWidget("Charts", this);
  charts_dock->setObjectName("charts");
  charts_dock->setWidget(new ChartsPanel(*workspace_));
  addDockWidget(Qt::RightDockWidgetArea, charts_dock);
  charts_dock->setVisible(false);

  // Log and progress of background runs.
  log_ = new QPlainTextEdit;
  log_->setReadOnly(true);
  log_->setMaximumBlockCount(5000);
  auto* log_dock = new QDockWidget("Log", this);
  log_dock->setObjectName("log");
  log_dock->setWidget(log_);
  addDockWidget(Qt::BottomDockWidgetArea, log_dock);
  resizeDocks({log_dock}, {70}, Qt::Vertical);  // the views get the height by default
  progress_bar_ = new QProgressBar;
  progress_bar_->setMaximumWidth(300);
  progress_bar_->setVisible(false);
  cancel_button_ = new QPushButton("Cancel");
  cancel_button_->setToolTip("cancel the run: the previous outputs stay");
  cancel_button_->setVisible(false);
  statusBar()->addPermanentWidget(progress_bar_);
  statusBar()->addPermanentWidget(cancel_button_);
  connect(cancel_button_, &QPushButton::clicked, runner_, &StageRunner::Cancel);
  connect(runner_, &StageRunner::LogLine, log_, &QPlainTextEdit::appendPlainText);
  connect(runner_, &StageRunner::ProgressChanged, this,
          [this](const QString& stage, qint64 done, qint64 total) {
            progress_bar_->setFormat(stage + ": %v/%m");
            progress_bar_->setRange(0, static_cast<int>(total));
            progress_bar_->setValue(static_cast<int>(done));
          });
  connect(runner_, &StageRunner::Finished, this, [this](bool ok, const QString& message) {
    progress_bar_->setVisible(false);
    cancel_button_->setVisible(false);
    stage_menu_->setEnabled(true);
    log_->appendPlainText(message);
    if (!ok && message != "cancelled") QMessageBox::warning(this, "Pipeline failed", message);
    const QString made = std::exchange(open_after_run_, QString());
    if (!made.isEmpty() && Project::Exists(made.toStdString())) {
      OpenPath(made);  // the project the run made from a bare dataset
    } else if (workspace_->is_open()) {
      workspace_->Reload();  // the new outputs
    }
  });
}

void MainWindow::BuildMenus() {
  QMenu* file = menuBar()->addMenu("&File");
  QAction* open = file->addAction("&Open...", this, [this] {
    const QString dir = QFileDialog::getExistingDirectory(this, "Open project folder or dataset");
    if (!dir.isEmpty()) OpenPath(dir);
  });
  open->setShortcut(QKeySequence::Open);
  recent_menu_ = file->addMenu("Open &Recent");
  QAction* reload = file->addAction("&Reload", this, [this] {
    if (workspace_->is_open()) OpenPath(QString::fromStdString(workspace_->model().source()));
  });
  reload->setShortcut(QKeySequence::Refresh);
  file->addSeparator();
  file->addAction("Save 3D view as &image...", this, [this] {
    const QString path =
        QFileDialog::getSaveFileName(this, "Save the 3D view", "view.png", "PNG images (*.png)");
    if (!path.isEmpty()) SaveViewImage(path);
  });
  file->addAction("Save &camera...", this, [this] {
    const QString path = QFileDialog::getSaveFileName(
        this, "Save the camera (semap render --camera)", "camera.json", "Semap cameras (*.json)");
    if (!path.isEmpty()) SaveCamera(path);
  });
  file->addSeparator();
  QAction* quit = file->addAction("&Quit", this, &QWidget::close);
  quit->setShortcut(QKeySequence::Quit);

  QMenu* view = menuBar()->addMenu("&View");
  view->setToolTipsVisible(true);  // why a layer is greyed out
  const char* names[kNumSceneLayers] = {"&Mesh",          "&Trajectory", "Camera &frustums",
                                        "&Octree voxels", "Ground &map", "LiDAR &points"};
  for (int i = 0; i < kNumSceneLayers; ++i) {
    const auto layer = static_cast<SceneLayer>(i);
    layer_actions_[i] = view->addAction(names[i]);
    layer_actions_[i]->setCheckable(true);
    layer_actions_[i]->setShortcut(QKeySequence(Qt::Key_1 + i));
    connect(layer_actions_[i], &QAction::toggled, this,
            [this, layer](bool on) { workspace_->SetLayerVisible(layer, on); });
  }
  view->addSeparator();
  QAction* reset = view->addAction("&Reset camera", this, [this] {
    view3d_->scene().ResetCamera();
    view3d_->Refresh();
  });
  reset->setShortcut(QKeySequence(Qt::Key_R));
  QAction* next =
      view->addAction("Next frame", this, [this] { ShowFrame(workspace_->current_frame() + 1); });
  next->setShortcut(QKeySequence(Qt::Key_Right));
  QAction* previous = view->addAction("Previous frame", this,
                                      [this] { ShowFrame(workspace_->current_frame() - 1); });
  previous->setShortcut(QKeySequence(Qt::Key_Left));
  view->addAction(play_action_);
  look_action_ = view->addAction("Drag &looks around (first person)");
  look_action_->setCheckable(true);
  look_action_->setShortcut(QKeySequence(Qt::Key_L));
  look_action_->setToolTip("a left drag turns the view about the eye instead of the focal point");
  connect(look_action_, &QAction::toggled, this,
          [this](bool on) { ChangeView([on](ViewState& v) { v.drag_looks_around = on; }); });
  truth_action_ = view->addAction("Overhead: the world's &truth from above");
  truth_action_->setCheckable(true);
  truth_action_->setShortcut(QKeySequence(Qt::Key_T));
  connect(truth_action_, &QAction::toggled, this, [this](bool on) {
    ChangeView([on](ViewState& v) { v.overhead_truth = on; });
    if (on) ShowTab("overhead");
  });
  // The camera with the frames: free, behind the vehicle, or through its camera.
  QMenu* follow = view->addMenu("Camera &follows");
  auto* follow_group = new QActionGroup(this);
  const std::pair<CameraFollow, const char*> kFollow[] = {
      {CameraFollow::kFree, "&Nothing (free camera)"},
      {CameraFollow::kChase, "The &vehicle (chase)"},
      {CameraFollow::kFirstPerson, "Its &camera (first person)"}};
  for (const auto& [mode, name] : kFollow) {
    QAction* a = follow->addAction(
        name, this, [this, mode = mode] { ChangeView([mode](ViewState& v) { v.follow = mode; }); });
    a->setCheckable(true);
    a->setChecked(mode == workspace_->view().follow);
    follow_group->addAction(a);
  }
  bookmark_menu_ = view->addMenu("&Bookmarks");
  view->addSeparator();
  // The docks can be closed and brought back (the log collapses out of the views' way).
  for (const char* name : {"legend", "charts", "log"}) {
    if (auto* dock = findChild<QDockWidget*>(name)) view->addAction(dock->toggleViewAction());
  }

  UpdateBookmarkMenu();
  stage_menu_ = menuBar()->addMenu("&Pipeline");
  BuildLabelMenu();
  BuildSceneEditMenu();
  QMenu* help = menuBar()->addMenu("&Help");
  QAction* keys = help->addAction("&Keyboard and mouse", this, [this] {
    if (workspace_->annotation() != nullptr) {
      label_view_->ShowHelp(!label_view_->help_shown());  // the labelling keys, over the image
    } else {
      ShowShortcutSheet();
    }
  });
  keys->setShortcut(QKeySequence(Qt::Key_F1));
  UpdateRecentMenu();
}

bool MainWindow::SaveViewImage(const QString& path) {
  view3d_->Refresh();
  if (!SaveImage(view3d_->grabFramebuffer(), path)) return false;
  Report("saved the 3D view to " + path);
  return true;
}

bool MainWindow::SaveCamera(const QString& path) {
  try {
    WriteViewCamera(path.toStdString(), view3d_->scene().GetCamera());
  } catch (const std::exception& e) {
    QMessageBox::warning(this, "Cannot save the camera", QString::fromStdString(e.what()));
    return false;
  }
  Report("saved the camera to " + path + " (semap render --camera " + path + ")");
  return true;
}

void MainWindow::ConnectWorkspace() {
  connect(workspace_, &Workspace::Opened, this, [this] {
    UpdateBookmarkMenu();
    SyncModelControls();
    SyncViewControls();
    const QString source = QString::fromStdString(workspace_->model().source().string());
    setWindowTitle("Semap viewer - " + source);
    statusBar()->showMessage(QString::fromStdString(workspace_->model().Describe()));
  });
  connect(workspace_, &Workspace::ViewChanged, this, &MainWindow::SyncViewControls);
  connect(workspace_, &Workspace::MeshChanged, this, &MainWindow::SyncViewControls);
  connect(workspace_, &Workspace::FrameChanged, this, [this](int frame) {
    const QSignalBlocker block_timeline(timeline_), block_spin(frame_spin_);
    timeline_->setValue(frame);
    frame_spin_->setValue(frame);
  });
  connect(workspace_, &Workspace::Message, this, &MainWindow::Report);
  connect(workspace_, &Workspace::AnnotationChanged, this, &MainWindow::OnAnnotationChanged);
  connect(workspace_, &Workspace::MeshAnnotationChanged, this,
          &MainWindow::OnMeshAnnotationChanged);
  connect(workspace_, &Workspace::LoadProgress, this,
          [this](const QString& what, qint64 done, qint64 total) {
            if (total > 0) {
              statusBar()->showMessage(
                  QString("reading the %1: %2 %").arg(what).arg(100 * done / total));
            }
          });
  connect(workspace_, &Workspace::LoadFinished, this,
          [this](const QString& what, const QString& error) {
            if (!error.isEmpty() && error != "cancelled") {
              QMessageBox::warning(this, "Cannot read the " + what, error);
            } else if (workspace_->is_open() && !workspace_->loading()) {
              statusBar()->showMessage(QString::fromStdString(workspace_->model().Describe()));
            }
            SyncViewControls();
          });
}

void MainWindow::SyncModelControls() {
  const SceneModel& model = workspace_->model();
  legend_->SetLabels(model.labels(), {}, model.HasLabels());
  {
    const QSignalBlocker block(mesh_combo_);
    mesh_combo_->clear();
    for (const MeshSource& mesh : model.meshes()) {
      mesh_combo_->addItem(QString::fromStdString(mesh.name));
    }
  }
  const int last = std::max(0, model.num_frames() - 1);
  const QSignalBlocker block_timeline(timeline_), block_spin(frame_spin_);
  timeline_->setRange(0, last);
  frame_spin_->setRange(0, last);
  timeline_->setValue(workspace_->current_frame());
  frame_spin_->setValue(workspace_->current_frame());
  // Every stage of the pipeline this project runs with.
  stage_menu_->clear();
  QAction* run_all = stage_menu_->addAction("Run &all stages", this, [this] { RunStages({}); });
  run_all->setShortcut(QKeySequence(QStringLiteral("Ctrl+R")));
  stage_menu_->addSeparator();
  try {
    const auto project = model.project_dir();
    const PipelineConfig config = project ? ProjectRunConfig(*project) : PipelineConfig{};
    const Pipeline pipeline = MakeDefaultPipeline(config);
    for (const auto& stage : pipeline.stages()) {
      const QString name = QString::fromStdString(stage->name());
      stage_menu_->addAction("Run " + name, this, [this, name] { RunStages({name}); });
    }
  } catch (const std::exception& e) {
    stage_menu_->addAction(QString::fromStdString(e.what()))->setEnabled(false);
  }
}

void MainWindow::SyncViewControls() {
  const ViewState& view = workspace_->view();
  const auto mesh = workspace_->mesh();
  const QSignalBlocker b1(mesh_combo_), b2(coloring_combo_), b3(side_combo_), b4(overlay_combo_),
      b5(source_combo_), b6(opacity_slider_), b7(side_by_side_check_), b8(octree_level_spin_),
      b9(octree_free_check_), b10(octree_coloring_combo_);
  // The mesh asked for, while it loads; else the one shown.
  if (!view.mesh.empty()) {
    mesh_combo_->setCurrentText(QString::fromStdString(view.mesh));
  } else if (mesh) {
    mesh_combo_->setCurrentText(QString::fromStdString(mesh->name));
  }
  // The colouring the mesh is drawn with (the one asked for may not exist for this mesh), and
  // only the colourings this mesh carries.
  coloring_combo_->setCurrentText(MeshColoringName(mesh ? mesh->coloring : view.coloring));
  if (auto* items = qobject_cast<QStandardItemModel*>(coloring_combo_->model())) {
    static const std::pair<MeshColoring, const char*> kWhat[] = {
        {MeshColoring::kLabel, "per face: its class"},
        {MeshColoring::kRgb, "per vertex: the fused image colour"},
        {MeshColoring::kHeight, "per vertex: height above the lowest point"},
        {MeshColoring::kConfidence,
         "per face: the share of its pixel votes for its label (semantic3d)"}};
    for (const auto& [coloring, what] : kWhat) {
      const int row = coloring_combo_->findText(MeshColoringName(coloring));
      const bool has = !mesh || CanColor(*mesh->mesh, coloring, mesh->mesh->face_quality);
      items->item(row)->setEnabled(has);
      items->item(row)->setToolTip(
          has ? what : QString("this mesh has no %1 colours").arg(MeshColoringName(coloring)));
    }
  }
  if (workspace_->is_open()) {
    QStringList ramp;
    if (mesh && mesh->coloring == MeshColoring::kConfidence) ramp << "mesh: vote share";
    if (view.octree_by_confidence && view.visible(SceneLayer::kOctree)) {
      ramp << "octree: class probability";
    }
    legend_->SetLabels(workspace_->model().labels(),
                       ramp.isEmpty() ? QString() : "confidence (" + ramp.join(", ") + "):",
                       workspace_->model().HasLabels());
  }
  side_combo_->setCurrentText(kImageSideNames.Name(view.image.side));
  overlay_combo_->setCurrentText(kImageOverlayNames.Name(view.image.overlay));
  source_combo_->setCurrentText(kOverlaySourceNames.Name(view.image.source));
  opacity_slider_->setValue(static_cast<int>(view.image.opacity * 100));
  side_by_side_check_->setChecked(view.image.side_by_side);
  octree_level_spin_->setValue(view.octree.max_level);
  octree_free_check_->setChecked(view.octree.show_free);
  octree_coloring_combo_->setCurrentText(view.octree_by_confidence ? "confidence" : "label");
  {
    const QSignalBlocker block(look_action_), block_truth(truth_action_);
    look_action_->setChecked(view.drag_looks_around);
    truth_action_->setChecked(view.overhead_truth);
  }
  for (int i = 0; i < kNumSceneLayers; ++i) {
    const QSignalBlocker block(layer_actions_[i]);
    layer_actions_[i]->setChecked(view.layers[i]);
  }
  // The viewer does not invent layers: the octree and map only when their stages ran.
  const bool open = workspace_->is_open();
  QAction* octree = layer_actions_[static_cast<int>(SceneLayer::kOctree)];
  octree->setEnabled(open && workspace_->model().octree_file());
  octree->setToolTip(octree->isEnabled() ? "" : "no octree in this project yet");
  QAction* map = layer_actions_[static_cast<int>(SceneLayer::kGroundMap)];
  map->setEnabled(workspace_->ground_map() != nullptr);
  map->setToolTip(map->isEnabled() ? "" : "no ground map in this project yet");
  const GroundMapLayer* ground_map = workspace_->ground_map();
  truth_action_->setEnabled(ground_map != nullptr && !ground_map->truth_colors().empty());
  truth_action_->setToolTip(
      truth_action_->isEnabled()
          ? "the overhead view shows the synthetic world's labels seen from above (the highest "
            "surface over each cell), on the map's grid, to compare with the map"
          : "only a synthetic world's ground map has a truth from above");
  QAction* points = layer_actions_[static_cast<int>(SceneLayer::kPoints)];
  const Dataset* dataset =
      open && workspace_->model().dataset() ? &*workspace_->model().dataset() : nullptr;
  points->setEnabled(dataset != nullptr && dataset->cam_from_velo() &&
                     std::any_of(dataset->frames().begin(), dataset->frames().end(),
                                 [](const FramePaths& f) { return f.velodyne.has_value(); }));
  points->setToolTip(points->isEnabled()
                         ? "the current frame's velodyne scan, coloured by the octree's class "
                           "where it has one, else by height"
                         : "this dataset has no velodyne scans");
}

void MainWindow::UpdateBookmarkMenu() {
  bookmark_menu_->clear();
  const bool open = workspace_->is_open();
  QAction* add = bookmark_menu_->addAction("&Add this view", this, [this] {
    const QString source = QString::fromStdString(workspace_->model().source().string());
    QSettings store("semap", "viewer");
    std::vector<ViewCamera> cameras = ViewSettings::LoadBookmarks(store, source);
    cameras.push_back(view3d_->scene().GetCamera());
    ViewSettings::SaveBookmarks(store, source, cameras);
    UpdateBookmarkMenu();
    Report(QString("bookmark %1 added (Ctrl+%1 goes back to it)")
               .arg(std::min<int>(cameras.size(), ViewSettings::kMaxBookmarks)));
  });
  add->setShortcut(QKeySequence("Ctrl+B"));
  add->setEnabled(open);
  if (!open) return;
  QSettings store("semap", "viewer");
  const std::vector<ViewCamera> cameras = ViewSettings::LoadBookmarks(
      store, QString::fromStdString(workspace_->model().source().string()));
  if (!cameras.empty()) bookmark_menu_->addSeparator();
  for (size_t i = 0; i < cameras.size(); ++i) {
    const ViewCamera camera = cameras[i];
    QAction* go = bookmark_menu_->addAction(
        QString("Bookmark &%1 (at %2, %3, %4)")
            .arg(i + 1)
            .arg(camera.position.x(), 0, 'f', 1)
            .arg(camera.position.y(), 0, 'f', 1)
            .arg(camera.position.z(), 0, 'f', 1),
        this, [this, camera] {
          ChangeView([](ViewState& v) { v.follow = CameraFollow::kFree; });
          view3d_->scene().SetCamera(camera);
          view3d_->Refresh();
        });
    go->setShortcut(QKeySequence(Qt::CTRL | (Qt::Key_1 + static_cast<int>(i))));
  }
}

void MainWindow::UpdateRecentMenu() {
  recent_menu_->clear();
  for (const QString& path : settings_.recent_projects) {
    recent_menu_->addAction(path, this, [this, path] { OpenPath(path); });
  }
  recent_menu_->setEnabled(!settings_.recent_projects.isEmpty());
}

bool MainWindow::OpenPath(const QString& path) {
  try {
    workspace_->Open(path.toStdString());
  } catch (const std::exception& e) {
    QMessageBox::warning(this, "Cannot open", QString::fromStdString(e.what()));
    return false;
  }
  settings_.AddRecent(path);
  UpdateRecentMenu();
  return true;
}

bool MainWindow::ShowAndOpen(const QString& path) {
  show();
  QElapsedTimer waited;
  waited.start();
  while (!(windowHandle() && windowHandle()->isExposed()) && waited.elapsed() < 2000) {
    QApplication::processEvents(QEventLoop::AllEvents, 10);
  }
  QApplication::processEvents();  // the first paint
  return path.isEmpty() || OpenPath(path);
}

void MainWindow::ShowFrame(int frame) { workspace_->SetFrame(frame); }

void MainWindow::Report(const QString& text) {
  pick_label_->setText(text);
  statusBar()->showMessage(text);
}

void MainWindow::RunStages(const QStringList& stages) {
  if (!workspace_->is_open()) {
    QMessageBox::information(this, "Run", "Open a project or a dataset first.");
    return;
  }
  const SceneModel& model = workspace_->model();
  if (model.project_dir() && !model.dataset()) {
    QMessageBox::warning(this, "Run", "The project's dataset is no longer where it was.");
    return;
  }
  const std::filesystem::path dataset =
      model.project_dir() ? model.dataset()->root() : model.source();
  std::vector<std::string> names;
  for (const QString& s : stages) names.push_back(s.toStdString());
  RunDialog dialog(dataset, model.project_dir(), names, this);
  if (dialog.exec() != QDialog::Accepted || !dialog.preview()) return;
  const RunPreview& preview = *dialog.preview();
  // A run from a bare dataset opens the project it made.
  open_after_run_ =
      model.project_dir() ? QString() : QString::fromStdString(preview.project.string());
  log_->appendPlainText(QString("run %1").arg(stages.isEmpty() ? "all stages" : stages.join(", ")));
  log_->appendPlainText(QString::fromStdString(preview.Describe()).trimmed());
  progress_bar_->setVisible(true);
  cancel_button_->setVisible(true);
  stage_menu_->setEnabled(false);
  runner_->Start(preview);
}

void MainWindow::ShowTab(const QString& name) {
  tabs_->setCurrentIndex(name == "overhead" ? 1 : 0);
}

bool MainWindow::SaveScreenshot(const QString& path) {
  view3d_->Refresh();
  return SaveImage(grab().toImage(), path);
}

bool MainWindow::SaveImage(const QImage& shown, const QString& path) {
  const QImage image = shown.convertToFormat(QImage::Format_RGB32);
  cv::Mat bgr;
  cv::cvtColor(cv::Mat(image.height(), image.width(), CV_8UC4, const_cast<uchar*>(image.bits()),
                       image.bytesPerLine()),
               bgr, cv::COLOR_BGRA2BGR);  // QImage's ARGB32 is B, G, R, A in memory
  try {
    WriteImage(path.toStdString(), bgr);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return false;
  }
  return true;
}

void MainWindow::closeEvent(QCloseEvent* event) {
  if (!ConfirmUnsavedLabels()) {
    event->ignore();
    return;
  }
  workspace_->StopAnnotation();
  if (runner_->running()) {
    runner_->Cancel();
    log_->appendPlainText("cancelling the run before closing...");
  }
  settings_.FromViewState(workspace_->view());
  settings_.window_geometry = saveGeometry();
  settings_.window_state = saveState();
  QSettings store("semap", "viewer");
  settings_.Save(store);
  event->accept();
}

void MainWindow::dragEnterEvent(QDragEnterEvent* event) {
  if (event->mimeData()->hasUrls()) event->acceptProposedAction();
}

void MainWindow::dropEvent(QDropEvent* event) {
  const QList<QUrl> urls = event->mimeData()->urls();
  if (!urls.isEmpty() && urls.front().isLocalFile()) OpenPath(urls.front().toLocalFile());
}

}  // namespace semap::ui
