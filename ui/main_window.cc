#include "ui/main_window.h"

#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QCloseEvent>
#include <QComboBox>
#include <QDockWidget>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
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
#include <QStandardItemModel>
#include <QStatusBar>
#include <QTabWidget>
#include <QThread>
#include <QTimer>
#include <QToolBar>
#include <QVBoxLayout>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "io/image_io.h"
#include "io/ply.h"
#include "octree/semantic_octree.h"
#include "ui/image_view.h"
#include "ui/legend.h"
#include "ui/map_view.h"
#include "ui/scene_setup.h"
#include "ui/stage_runner.h"
#include "ui/view3d.h"

namespace semap::ui {

namespace {

// Stage names of `semap run`, in order, for the Pipeline menu.
const QStringList kStages = {"check", "depth", "odometry", "fusion"};

QComboBox* Combo(const QStringList& items, const QString& current) {
  auto* combo = new QComboBox;
  combo->addItems(items);
  combo->setCurrentText(current);
  return combo;
}

}  // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
  setWindowTitle("Semap viewer");
  setAcceptDrops(true);
  QSettings store("semap", "viewer");
  settings_ = ViewSettings::Load(store);
  runner_ = new StageRunner(this);
  BuildViews();
  BuildDocks();
  BuildMenus();
  ApplySettings();
  if (!restoreGeometry(settings_.window_geometry)) resize(1600, 950);
  restoreState(settings_.window_state);
  statusBar()->showMessage("File > Open a project folder or dataset, or drop one here");
}

MainWindow::~MainWindow() {
  // A read in flight cannot be cancelled; its result must not arrive at a destroyed window.
  if (octree_thread_ != nullptr) octree_thread_->wait();
}

bool MainWindow::Loading() const { return octree_thread_ != nullptr; }

void MainWindow::BuildViews() {
  view3d_ = new View3D;
  connect(view3d_, &View3D::Picked, this, &MainWindow::OnPick);
  connect(view3d_, &View3D::CameraDoubleClicked, this, [this](int frame) { ShowFrame(frame); });

  // Image view with its controls above it.
  image_view_ = new ImageView;
  connect(image_view_, &ImageView::PixelClicked, this, &MainWindow::OnPixel);
  side_combo_ = Combo({"left", "right"}, settings_.image_side);
  overlay_combo_ = Combo({"none", "labels", "depth"}, settings_.overlay);
  source_combo_ = Combo({"gt", "pred"}, settings_.overlay_source);
  source_combo_->setToolTip("overlay from the ground truth or the prediction");
  opacity_slider_ = new QSlider(Qt::Horizontal);
  opacity_slider_->setRange(0, 100);
  opacity_slider_->setValue(static_cast<int>(settings_.overlay_opacity * 100));
  opacity_slider_->setToolTip("overlay opacity");
  side_by_side_check_ = new QCheckBox("gt vs prediction");
  side_by_side_check_->setChecked(settings_.side_by_side);
  for (QComboBox* combo : {side_combo_, overlay_combo_, source_combo_}) {
    connect(combo, &QComboBox::currentTextChanged, this, [this] { UpdateImage(); });
  }
  connect(opacity_slider_, &QSlider::valueChanged, this, [this] { UpdateImage(); });
  connect(side_by_side_check_, &QCheckBox::toggled, this, [this] { UpdateImage(); });
  auto* controls = new QHBoxLayout;
  controls->addWidget(side_combo_);
  controls->addWidget(new QLabel("overlay"));
  controls->addWidget(overlay_combo_);
  controls->addWidget(source_combo_);
  controls->addWidget(new QLabel("opacity"));
  controls->addWidget(opacity_slider_, 1);
  controls->addWidget(side_by_side_check_);
  auto* image_panel = new QWidget;
  auto* image_layout = new QVBoxLayout(image_panel);
  image_layout->setContentsMargins(0, 0, 0, 0);
  image_layout->addLayout(controls);
  image_layout->addWidget(image_view_, 1);

  map_view_ = new MapView;
  connect(map_view_, &MapView::FrameClicked, this, [this](int frame) { ShowFrame(frame); });
  connect(map_view_, &MapView::GroundClicked, this, [this](double x, double z) {
    if (!ground_map_) return;
    if (const auto cell = ground_map_->CellAt(x, z)) {
      Report(QString::fromStdString(DescribeMapCell(*cell, ground_map_->labels())));
    }
  });
  tabs_ = new QTabWidget;
  tabs_->addTab(image_panel, "Image");
  tabs_->addTab(map_view_, "Overhead");

  auto* splitter = new QSplitter(Qt::Vertical);
  splitter->setObjectName("views");
  splitter->addWidget(view3d_);
  splitter->addWidget(tabs_);
  splitter->setStretchFactor(0, 3);
  splitter->setStretchFactor(1, 2);

  // Timeline under the views.
  timeline_ = new QSlider(Qt::Horizontal);
  timeline_->setRange(0, 0);
  frame_spin_ = new QSpinBox;
  frame_spin_->setRange(0, 0);
  connect(timeline_, &QSlider::valueChanged, this, [this](int frame) { ShowFrame(frame); });
  connect(frame_spin_, qOverload<int>(&QSpinBox::valueChanged), this,
          [this](int frame) { ShowFrame(frame); });
  play_timer_ = new QTimer(this);
  play_timer_->setInterval(100);
  connect(play_timer_, &QTimer::timeout, this, [this] {
    if (!model_ || current_frame_ + 1 >= model_->num_frames()) {
      play_action_->setChecked(false);
      return;
    }
    ShowFrame(current_frame_ + 1);
  });
  auto* timeline_row = new QHBoxLayout;
  auto* play_button = new QToolBar;
  play_action_ = play_button->addAction("Play");
  play_action_->setCheckable(true);
  play_action_->setShortcut(Qt::Key_Space);
  connect(play_action_, &QAction::toggled, this,
          [this](bool on) { on ? play_timer_->start() : play_timer_->stop(); });
  timeline_row->addWidget(play_button);
  timeline_row->addWidget(new QLabel("frame"));
  timeline_row->addWidget(frame_spin_);
  timeline_row->addWidget(timeline_, 1);

  auto* central = new QWidget;
  auto* layout = new QVBoxLayout(central);
  layout->addWidget(splitter, 1);
  layout->addLayout(timeline_row);
  setCentralWidget(central);
}

void MainWindow::BuildDocks() {
  // Legend and the pick readout.
  auto* legend_panel = new QWidget;
  auto* legend_layout = new QVBoxLayout(legend_panel);
  mesh_combo_ = new QComboBox;
  coloring_combo_ = Combo({"label", "rgb", "height", "confidence"}, settings_.mesh_coloring);
  connect(mesh_combo_, &QComboBox::currentTextChanged, this, [this] { LoadMesh(); });
  connect(coloring_combo_, &QComboBox::currentTextChanged, this, [this] { LoadMesh(); });
  auto* form = new QFormLayout;
  form->addRow("mesh", mesh_combo_);
  form->addRow("colour by", coloring_combo_);
  octree_level_spin_ = new QSpinBox;
  octree_level_spin_->setRange(1, 16);
  octree_level_spin_->setValue(settings_.octree_level);
  octree_level_spin_->setToolTip("finest octree level drawn (16: the leaves)");
  octree_free_check_ = new QCheckBox("free space");
  octree_free_check_->setChecked(settings_.octree_free);
  octree_coloring_combo_ = Combo({"label", "confidence"}, "label");
  connect(octree_level_spin_, qOverload<int>(&QSpinBox::valueChanged), this,
          [this] { UpdateVoxels(); });
  connect(octree_free_check_, &QCheckBox::toggled, this, [this] { UpdateVoxels(); });
  connect(octree_coloring_combo_, &QComboBox::currentTextChanged, this, [this] { UpdateVoxels(); });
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
  auto* legend_dock = new QDockWidget("Legend", this);
  legend_dock->setObjectName("legend");
  legend_dock->setWidget(legend_panel);
  addDockWidget(Qt::LeftDockWidgetArea, legend_dock);

  // Log and progress of background runs.
  log_ = new QPlainTextEdit;
  log_->setReadOnly(true);
  log_->setMaximumBlockCount(5000);
  auto* log_dock = new QDockWidget("Log", this);
  log_dock->setObjectName("log");
  log_dock->setWidget(log_);
  addDockWidget(Qt::BottomDockWidgetArea, log_dock);
  resizeDocks({log_dock}, {110}, Qt::Vertical);  // the views get the height by default
  progress_bar_ = new QProgressBar;
  progress_bar_->setMaximumWidth(300);
  progress_bar_->setVisible(false);
  cancel_button_ = new QPushButton("Cancel");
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
    if (model_) OpenPath(QString::fromStdString(model_->source().string()));  // new outputs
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
    if (model_) OpenPath(QString::fromStdString(model_->source().string()));
  });
  reload->setShortcut(QKeySequence::Refresh);
  file->addSeparator();
  QAction* quit = file->addAction("&Quit", this, &QWidget::close);
  quit->setShortcut(QKeySequence::Quit);

  QMenu* view = menuBar()->addMenu("&View");
  const char* names[3] = {"&Mesh", "&Trajectory", "Camera &frustums"};
  const bool shown[3] = {settings_.show_mesh, settings_.show_trajectory, settings_.show_frustums};
  for (int i = 0; i < 3; ++i) {
    layer_actions_[i] = view->addAction(names[i]);
    layer_actions_[i]->setCheckable(true);
    layer_actions_[i]->setChecked(shown[i]);
    layer_actions_[i]->setShortcut(QKeySequence(Qt::Key_1 + i));
    connect(layer_actions_[i], &QAction::toggled, this, [this, i](bool on) {
      view3d_->scene().SetLayerVisible(static_cast<SceneLayer>(i), on);
      view3d_->Refresh();
    });
  }
  // Enabled once their stages' outputs exist; the viewer does not invent them.
  octree_action_ = view->addAction("&Octree voxels");
  octree_action_->setCheckable(true);
  octree_action_->setChecked(settings_.show_octree);
  octree_action_->setShortcut(QKeySequence(Qt::Key_4));
  octree_action_->setEnabled(false);
  connect(octree_action_, &QAction::toggled, this, [this](bool on) {
    view3d_->scene().SetLayerVisible(SceneLayer::kOctree, on);
    view3d_->Refresh();
  });
  map_action_ = view->addAction("Ground &map");
  map_action_->setCheckable(true);
  map_action_->setChecked(settings_.show_ground_map);
  map_action_->setShortcut(QKeySequence(Qt::Key_5));
  map_action_->setEnabled(false);
  connect(map_action_, &QAction::toggled, this, [this](bool on) {
    view3d_->scene().SetLayerVisible(SceneLayer::kGroundMap, on);
    view3d_->Refresh();
  });
  view->addSeparator();
  QAction* reset = view->addAction("&Reset camera", this, [this] {
    view3d_->scene().ResetCamera();
    view3d_->Refresh();
  });
  reset->setShortcut(QKeySequence(Qt::Key_R));
  QAction* next = view->addAction("Next frame", this, [this] { ShowFrame(current_frame_ + 1); });
  next->setShortcut(QKeySequence(Qt::Key_Right));
  QAction* previous =
      view->addAction("Previous frame", this, [this] { ShowFrame(current_frame_ - 1); });
  previous->setShortcut(QKeySequence(Qt::Key_Left));
  view->addAction(play_action_);

  stage_menu_ = menuBar()->addMenu("&Pipeline");
  QAction* run_all = stage_menu_->addAction("Run &all stages", this, [this] { RunStages({}); });
  run_all->setShortcut(QKeySequence(QStringLiteral("Ctrl+R")));
  stage_menu_->addSeparator();
  for (const QString& stage : kStages) {
    stage_menu_->addAction("Run " + stage, this, [this, stage] { RunStages({stage}); });
  }
  UpdateRecentMenu();
}

void MainWindow::ApplySettings() {
  SceneRenderer& scene = view3d_->scene();
  scene.SetLayerVisible(SceneLayer::kMesh, settings_.show_mesh);
  scene.SetLayerVisible(SceneLayer::kTrajectory, settings_.show_trajectory);
  scene.SetLayerVisible(SceneLayer::kFrustums, settings_.show_frustums);
  scene.SetLayerVisible(SceneLayer::kOctree, settings_.show_octree);
  scene.SetLayerVisible(SceneLayer::kGroundMap, settings_.show_ground_map);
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
    SceneModel model = SceneModel::Open(path.toStdString());
    const bool same = model_ && model_->source() == model.source();
    model_ = std::move(model);
    settings_.AddRecent(path);
    UpdateRecentMenu();
    legend_->SetLabels(model_->labels());
    const QString previous_mesh = mesh_combo_->currentText();
    {
      const QSignalBlocker block(mesh_combo_);
      mesh_combo_->clear();
      for (const MeshSource& mesh : model_->meshes()) {
        mesh_combo_->addItem(QString::fromStdString(mesh.name));
      }
      if (same) {
        mesh_combo_->setCurrentText(previous_mesh);
      } else if (const auto index =
                     ChooseMesh(*model_, "",
                                ParseMeshColoring(coloring_combo_->currentText().toStdString()))) {
        mesh_combo_->setCurrentIndex(static_cast<int>(*index));
      }
    }
    const int frames = model_->num_frames();
    timeline_->blockSignals(true);
    frame_spin_->blockSignals(true);
    timeline_->setRange(0, std::max(0, frames - 1));
    frame_spin_->setRange(0, std::max(0, frames - 1));
    timeline_->blockSignals(false);
    frame_spin_->blockSignals(false);
    LoadOctree();
    ShowTrajectory(*model_, view3d_->scene());
    map_view_->SetTrajectory(model_->trajectory());
    LoadGroundMap();
    LoadMesh();
    if (!same) view3d_->scene().ResetCamera();
    ShowFrame(same ? std::min(current_frame_, frames - 1) : 0);
    setWindowTitle("Semap viewer - " + path);
    statusBar()->showMessage(QString::fromStdString(model_->Describe()));
    return true;
  } catch (const std::exception& e) {
    QMessageBox::warning(this, "Cannot open", QString::fromStdString(e.what()));
    return false;
  }
}

void MainWindow::LoadMesh() {
  if (!model_) return;
  SceneRenderer& scene = view3d_->scene();
  mesh_ = TriangleMesh();
  try {
    const int index = mesh_combo_->currentIndex();
    if (index >= 0 && index < static_cast<int>(model_->meshes().size())) {
      mesh_ = ReadPlyMesh(model_->meshes()[index].path);
    }
    UpdateColoringChoices();
    const MeshColoring requested = ParseMeshColoring(coloring_combo_->currentText().toStdString());
    const MeshColoring used = BestColoring(mesh_, requested, mesh_.face_quality);
    if (used != requested && !mesh_.faces.empty()) {
      statusBar()->showMessage(QString("this mesh has no %1 colours; coloured by %2")
                                   .arg(MeshColoringName(requested), MeshColoringName(used)));
    }
    legend_->SetLabels(model_->labels(), used == MeshColoring::kConfidence);
    scene.SetMesh(mesh_, ColorMesh(mesh_, used, model_->labels(), mesh_.face_quality));
  } catch (const std::exception& e) {
    mesh_ = TriangleMesh();
    scene.SetMesh(mesh_, {});
    QMessageBox::warning(this, "Cannot read mesh", QString::fromStdString(e.what()));
  }
  view3d_->Refresh();
}

void MainWindow::UpdateColoringChoices() {
  auto* items = qobject_cast<QStandardItemModel*>(coloring_combo_->model());
  const int row = coloring_combo_->findText("confidence");
  if (items == nullptr || row < 0) return;
  const bool has = !mesh_.face_quality.empty();
  items->item(row)->setEnabled(has);
  items->item(row)->setToolTip(
      has ? "per face: the share of its pixel votes for its label (semantic3d)"
          : "this mesh has no per-face confidence (only the semantic3d stage's mesh has one)");
}

void MainWindow::LoadGroundMap() {
  ground_map_.reset();
  if (model_->map_file()) {
    try {
      ground_map_ = GroundMapLayer::Load(model_->map_file()->parent_path(), model_->trajectory());
    } catch (const std::exception& e) {
      QMessageBox::warning(this, "Cannot read ground map", QString::fromStdString(e.what()));
    }
  }
  view3d_->scene().SetGroundMap(ground_map_ ? &*ground_map_ : nullptr);
  map_view_->SetGroundMap(ground_map_ ? &*ground_map_ : nullptr);
  map_action_->setEnabled(ground_map_.has_value());
  map_action_->setToolTip(ground_map_ ? "" : "no ground map in this project yet");
}

void MainWindow::LoadOctree() {
  octree_.reset();
  octree_action_->setEnabled(false);
  octree_action_->setToolTip("no octree in this project yet");
  UpdateVoxels();
  if (!model_->octree_file() || octree_thread_ != nullptr) {
    // A read in flight reports to OnOctreeRead, which starts the newer one.
    octree_pending_ = model_->octree_file().has_value() && octree_thread_ != nullptr;
    return;
  }
  // Reading a large tree takes seconds (2.3 s for the demo's 4.9 M leaves): in the background,
  // so that the window shows the mesh and the map at once and stays responsive.
  const std::filesystem::path file = *model_->octree_file();
  octree_action_->setToolTip("reading the octree...");
  octree_thread_ = QThread::create([this, file] {
    auto octree = std::make_shared<std::unique_ptr<SemanticOctree>>();
    QString error;
    try {
      *octree = std::make_unique<SemanticOctree>(SemanticOctree::Read(file));
    } catch (const std::exception& e) {
      error = QString::fromStdString(e.what());
    }
    QMetaObject::invokeMethod(
        this, [this, file, octree, error] { OnOctreeRead(file, std::move(*octree), error); },
        Qt::QueuedConnection);
  });
  connect(octree_thread_, &QThread::finished, octree_thread_, &QObject::deleteLater);
  octree_thread_->start();
}

void MainWindow::OnOctreeRead(const std::filesystem::path& file,
                              std::unique_ptr<SemanticOctree> octree, const QString& error) {
  octree_thread_->wait();  // finished: it only had to return
  octree_thread_ = nullptr;
  if (!model_ || !model_->octree_file() || *model_->octree_file() != file || octree_pending_) {
    octree_pending_ = false;
    if (model_) LoadOctree();  // another project (or a reload) was opened meanwhile
    return;
  }
  if (!error.isEmpty()) QMessageBox::warning(this, "Cannot read octree", error);
  octree_ = std::move(octree);
  octree_action_->setEnabled(octree_ != nullptr);
  octree_action_->setToolTip(octree_ ? "" : "the octree could not be read");
  UpdateVoxels();
}

void MainWindow::UpdateVoxels() {
  if (!model_) return;
  VoxelSet voxels;
  if (octree_) {
    VoxelLayerOptions options;
    options.max_level = octree_level_spin_->value();
    options.show_free = octree_free_check_->isChecked();
    voxels = CollectVoxels(*octree_, options);
    if (voxels.level != options.max_level) {
      statusBar()->showMessage(QString("octree: %1 cells at level %2 (coarsened to stay fluid)")
                                   .arg(voxels.centres.size())
                                   .arg(voxels.level));
    }
  }
  view3d_->scene().SetVoxels(voxels, LabelPalette(model_->labels()),
                             octree_coloring_combo_->currentText() == "confidence");
  view3d_->Refresh();
}

void MainWindow::ShowFrame(int frame) {
  if (!model_ || model_->num_frames() == 0) return;
  frame = std::clamp(frame, 0, model_->num_frames() - 1);
  current_frame_ = frame;
  timeline_->blockSignals(true);
  frame_spin_->blockSignals(true);
  timeline_->setValue(frame);
  frame_spin_->setValue(frame);
  timeline_->blockSignals(false);
  frame_spin_->blockSignals(false);
  view3d_->scene().HighlightFrame(frame);
  view3d_->Refresh();
  map_view_->SetCurrentFrame(frame);
  try {
    frame_ = model_->LoadFrame(frame);
  } catch (const std::exception& e) {
    frame_.reset();
    image_view_->SetImage({}, QString::fromStdString(e.what()));
    return;
  }
  UpdateImage();
}

ImageViewOptions MainWindow::CurrentImageOptions() const {
  ImageViewOptions options;
  options.side = side_combo_->currentText() == "right" ? ImageSide::kRight : ImageSide::kLeft;
  const QString overlay = overlay_combo_->currentText();
  options.overlay = overlay == "none"     ? ImageOverlay::kNone
                    : overlay == "labels" ? ImageOverlay::kLabels
                                          : ImageOverlay::kDepth;
  options.source = source_combo_->currentText() == "pred" ? OverlaySource::kPrediction
                                                          : OverlaySource::kGroundTruth;
  options.opacity = opacity_slider_->value() / 100.0;
  options.side_by_side = side_by_side_check_->isChecked();
  return options;
}

void MainWindow::UpdateImage() {
  if (!model_ || !frame_) {
    image_view_->SetImage({}, "no images");
    return;
  }
  image_view_->SetImage(ComposeImage(*frame_, model_->labels(), CurrentImageOptions()),
                        "this dataset has no images");
}

void MainWindow::OnPick(const ScenePick& pick) {
  if (!model_) return;
  switch (pick.kind) {
    case ScenePick::Kind::kNothing:
      Report("nothing under the cursor");
      break;
    case ScenePick::Kind::kMeshFace:
      Report(QString::fromStdString(
          mesh_combo_->currentText().toStdString() +
          " mesh: " + DescribeFace(*model_, mesh_, pick.face, pick.point, mesh_.face_quality)));
      break;
    case ScenePick::Kind::kMapCell:
      if (const auto cell =
              ground_map_ ? ground_map_->CellAt(pick.point.x(), pick.point.z()) : std::nullopt) {
        Report(QString::fromStdString(DescribeMapCell(*cell, ground_map_->labels())));
      }
      break;
    case ScenePick::Kind::kVoxel:
      Report(QString::fromStdString("octree " +
                                    DescribeVoxel(*model_, view3d_->scene().voxels(), pick.voxel)));
      break;
    case ScenePick::Kind::kCamera:
      Report(QString("camera of frame %1 (double-click to go there)").arg(pick.frame));
      break;
  }
}

void MainWindow::OnPixel(const QPoint& pixel) {
  if (!model_ || !frame_ || frame_->left.empty()) return;
  const auto uv = FramePixel({pixel.x(), pixel.y()}, frame_->left.size(), CurrentImageOptions());
  if (!uv) return;
  Report(QString::fromStdString(DescribePixel(*frame_, model_->labels(), *uv)));
}

void MainWindow::Report(const QString& text) {
  pick_label_->setText(text);
  statusBar()->showMessage(text);
}

void MainWindow::RunStages(const QStringList& stages) {
  if (!model_) {
    QMessageBox::information(this, "Run", "Open a project or a dataset first.");
    return;
  }
  QString dataset, project;
  if (model_->project_dir()) {
    project = QString::fromStdString(model_->project_dir()->string());
    if (!model_->dataset()) {
      QMessageBox::warning(this, "Run", "The project's dataset is no longer where it was.");
      return;
    }
    dataset = QString::fromStdString(model_->dataset()->root().string());
  } else {
    dataset = QString::fromStdString(model_->source().string());
    project = QFileDialog::getExistingDirectory(this, "Project folder to write");
    if (project.isEmpty()) return;
  }
  log_->appendPlainText(QString("run %1").arg(stages.isEmpty() ? "all stages" : stages.join(", ")));
  progress_bar_->setVisible(true);
  cancel_button_->setVisible(true);
  stage_menu_->setEnabled(false);
  runner_->Start(dataset, project, stages, model_->dataset()->has_poses());
}

void MainWindow::ShowTab(const QString& name) {
  tabs_->setCurrentIndex(name == "overhead" ? 1 : 0);
}

bool MainWindow::SaveScreenshot(const QString& path) {
  view3d_->Refresh();
  const QImage image = grab().toImage().convertToFormat(QImage::Format_RGB32);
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
  if (runner_->running()) {
    runner_->Cancel();
    log_->appendPlainText("cancelling the run before closing...");
  }
  settings_.show_mesh = layer_actions_[0]->isChecked();
  settings_.show_trajectory = layer_actions_[1]->isChecked();
  settings_.show_frustums = layer_actions_[2]->isChecked();
  settings_.show_octree = octree_action_->isChecked();
  settings_.show_ground_map = map_action_->isChecked();
  settings_.octree_level = octree_level_spin_->value();
  settings_.octree_free = octree_free_check_->isChecked();
  settings_.mesh_coloring = coloring_combo_->currentText();
  settings_.image_side = side_combo_->currentText();
  settings_.overlay = overlay_combo_->currentText();
  settings_.overlay_source = source_combo_->currentText();
  settings_.overlay_opacity = opacity_slider_->value() / 100.0;
  settings_.side_by_side = side_by_side_check_->isChecked();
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
