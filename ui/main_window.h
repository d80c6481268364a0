#pragma once
// The viewer's main window: a shell that lays out the views (3D, image, overhead) around a
// timeline, the legend with the view controls, the pick readout and the pipeline's log and
// progress, and wires them to one Workspace, which holds all the state (ui/workspace/). The
// controls write the workspace's view; its signals update the controls.

#include <QMainWindow>

#include "ui/workspace/view_camera.h"
#include "ui/workspace/view_settings.h"
#include "ui/workspace/workspace.h"

class QAction;
class QCheckBox;
class QComboBox;
class QDockWidget;
class QLabel;
class QMenu;
class QPlainTextEdit;
class QProgressBar;
class QPushButton;
class QSlider;
class QSpinBox;
class QTabWidget;
class QTimer;

namespace semap::ui {

class ImageView;
class LabelPanel;
class LabelView;
class Legend;
class StatusStrip;
class MapView;
class StageRunner;
class View3D;

class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  Workspace& workspace() { return *workspace_; }
  /// Opens a project folder or dataset; an error becomes a message box, the previous scene
  /// stays. Returns whether it opened.
  bool OpenPath(const QString& path);
  /// Shows the window and lets it draw once (at most 2 s), then opens `path` (empty: nothing):
  /// the window is on screen before a large project is read (docs/viewer.md: first window).
  bool ShowAndOpen(const QString& path);
  /// Moves the timeline to `frame` (clamped): image, overhead and 3D highlight follow.
  void ShowFrame(int frame);
  /// "image" or "overhead".
  void ShowTab(const QString& name);
  /// The whole window as a PNG, written atomically; false (and a message on stderr) on failure.
  bool SaveScreenshot(const QString& path);
  /// The 3D view alone as a PNG (File > Save 3D view as image), atomically.
  bool SaveViewImage(const QString& path);
  /// The 3D view's camera as a `semap render --camera` file (File > Save camera).
  bool SaveCamera(const QString& path);
  /// The keys (from the menus' actions) and the mouse, as rich text (Help, F1).
  QString ShortcutSheet() const;
  /// Whether a layer is still being read in the background.
  bool Loading() const;
  /// Labelling mode on the open frames (`semap annotate`, Label > Label frames); an error
  /// becomes a message box. Returns whether it started.
  bool StartLabelling(AnnotationSetup setup);
  /// 3D labelling of the open project's mesh (Label > Label the 3D model; `mesh` as `semap
  /// annotate --mesh`, `labelset` "" = the project's); an error becomes a message box. Returns
  /// whether it started.
  bool StartMeshLabelling(const std::string& mesh = "", const std::string& labelset = "");
  /// Scene editing of the open project (Scene > Edit the scene); an error becomes a message
  /// box. Returns whether it started.
  bool StartSceneEditing();
  LabelView* label_view() const { return label_view_; }
  /// The 3D view (for input in tests) and its camera.
  QWidget* view3d() const;
  ViewCamera camera() const;
  LabelPanel* label_panel() const { return label_panel_; }

 protected:
  void closeEvent(QCloseEvent* event) override;
  void dragEnterEvent(QDragEnterEvent* event) override;
  void dropEvent(QDropEvent* event) override;

 private:
  void BuildViews();
  void BuildMenus();
  void BuildDocks();
  void ConnectWorkspace();
  void UpdateRecentMenu();
  /// View > Bookmarks for the open source (Ctrl+B adds, Ctrl+1..9 go back).
  void UpdateBookmarkMenu();
  /// The controls from the workspace's model and view (signals blocked while they change).
  void SyncModelControls();
  void SyncViewControls();
  /// Applies one change to the workspace's view.
  void ChangeView(const std::function<void(ViewState&)>& change);
  void RunStages(const QStringList& stages);
  void BuildLabelMenu();
  /// Label > Label the 3D model and its tools (ui/main_window_mesh_labelling.cc).
  void BuildMeshLabelMenu();
  /// Switches the keys and the tools' actions between viewing and 3D labelling.
  void OnMeshAnnotationChanged();
  /// Scene > Edit the scene and its actions (ui/main_window_scene_edit.cc).
  void BuildSceneEditMenu();
  void OnSceneEditChanged();
  /// A frame's labels before and after the scene edits, side by side, in a dialog.
  void ShowBeforeAfter(const QString& labels_dir, const QString& dataset, const QString& summary);
  /// Switches the image tab, the dock and the keys between viewing and labelling.
  void OnAnnotationChanged();
  /// Asks before unsaved labels are lost; false: the user cancelled.
  bool ConfirmUnsavedLabels();
  void Report(const QString& text);
  void ShowShortcutSheet();
  /// `image` as a PNG at `path`, atomically; false (and a message on stderr) on failure.
  bool SaveImage(const QImage& image, const QString& path);

  Workspace* workspace_ = nullptr;
  ViewSettings settings_;

  View3D* view3d_ = nullptr;
  ImageView* image_view_ = nullptr;
  LabelView* label_view_ = nullptr;
  LabelPanel* label_panel_ = nullptr;
  QDockWidget* label_dock_ = nullptr;
  QDockWidget* legend_dock_ = nullptr;
  StatusStrip* status_strip_ = nullptr;
  QWidget* image_panel_ = nullptr;
  QMenu* label_menu_ = nullptr;
  QList<QAction*> class_actions_;  ///< 1-9, 0 while labelling
  QList<QAction*> mesh_actions_;   ///< enabled while labelling in 3D
  QList<QAction*> scene_actions_;  ///< enabled while editing the scene
  MapView* map_view_ = nullptr;
  QTabWidget* tabs_ = nullptr;
  Legend* legend_ = nullptr;
  QLabel* pick_label_ = nullptr;
  QComboBox* mesh_combo_ = nullptr;
  QComboBox* coloring_combo_ = nullptr;
  QComboBox* side_combo_ = nullptr;
  QComboBox* overlay_combo_ = nullptr;
  QComboBox* source_combo_ = nullptr;
  QSlider* opacity_slider_ = nullptr;
  QSpinBox* octree_level_spin_ = nullptr;
  QCheckBox* octree_free_check_ = nullptr;
  QComboBox* octree_coloring_combo_ = nullptr;
  QCheckBox* side_by_side_check_ = nullptr;
  QSlider* timeline_ = nullptr;
  QSpinBox* frame_spin_ = nullptr;
  QTimer* play_timer_ = nullptr;
  QAction* play_action_ = nullptr;
  QAction* layer_actions_[kNumSceneLayers] = {};
  QAction* look_action_ = nullptr;
  QAction* truth_action_ = nullptr;
  QMenu* recent_menu_ = nullptr;
  QMenu* bookmark_menu_ = nullptr;
  QMenu* stage_menu_ = nullptr;
  QPlainTextEdit* log_ = nullptr;
  QProgressBar* progress_bar_ = nullptr;
  QPushButton* cancel_button_ = nullptr;
  StageRunner* runner_ = nullptr;
  QString open_after_run_;  ///< the project a run from a bare dataset is making
};

}  // namespace semap::ui
