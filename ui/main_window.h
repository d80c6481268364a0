#pragma once
// The viewer's main window: 3D view, image view and overhead view around a timeline, with the
// legend, pick readout and the pipeline's log and progress in docks. Owns the SceneModel.

#include <QMainWindow>
#include <memory>
#include <optional>

#include "core/mesh.h"
#include "ui/ground_map_layer.h"
#include "ui/image_compose.h"
#include "ui/scene_model.h"
#include "ui/view_settings.h"

class QAction;
class QCheckBox;
class QComboBox;
class QLabel;
class QMenu;
class QPlainTextEdit;
class QProgressBar;
class QPushButton;
class QSlider;
class QSpinBox;
class QTabWidget;
class QThread;
class QTimer;

namespace semap {
class SemanticOctree;
}

namespace semap::ui {

class ImageView;
class Legend;
class MapView;
class StageRunner;
class View3D;
struct ScenePick;

class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  /// Opens a project folder or dataset; an error becomes a message box, the previous scene
  /// stays. Returns whether it opened.
  bool OpenPath(const QString& path);
  /// Moves the timeline to `frame` (clamped): image, overhead and 3D highlight follow.
  void ShowFrame(int frame);
  /// "image" or "overhead".
  void ShowTab(const QString& name);
  /// The whole window as a PNG, written atomically; false (and a message on stderr) on failure.
  bool SaveScreenshot(const QString& path);
  /// Whether a layer is still being read in the background (the octree).
  bool Loading() const;

 protected:
  void closeEvent(QCloseEvent* event) override;
  void dragEnterEvent(QDragEnterEvent* event) override;
  void dropEvent(QDropEvent* event) override;

 private:
  void BuildViews();
  void BuildMenus();
  void BuildDocks();
  void ApplySettings();
  void UpdateRecentMenu();
  void LoadMesh();
  /// Reads the octree in a background thread; OnOctreeRead shows it.
  void LoadOctree();
  void OnOctreeRead(const std::filesystem::path& file, std::unique_ptr<SemanticOctree> octree,
                    const QString& error);
  void LoadGroundMap();
  /// Enables the "confidence" colouring only for a mesh that carries one.
  void UpdateColoringChoices();
  void UpdateVoxels();
  void UpdateImage();
  void OnPick(const ScenePick& pick);
  void OnPixel(const QPoint& pixel);
  void RunStages(const QStringList& stages);
  ImageViewOptions CurrentImageOptions() const;
  void Report(const QString& text);

  ViewSettings settings_;
  std::optional<SceneModel> model_;
  TriangleMesh mesh_;  ///< with the semantic3d face confidence in face_quality, if any
  std::optional<GroundMapLayer> ground_map_;
  std::unique_ptr<SemanticOctree> octree_;
  QThread* octree_thread_ = nullptr;  ///< the read in flight, if any
  bool octree_pending_ = false;       ///< another project's octree to read after it
  std::optional<FrameImages> frame_;
  int current_frame_ = 0;

  View3D* view3d_ = nullptr;
  ImageView* image_view_ = nullptr;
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
  QAction* layer_actions_[3] = {};
  QAction* octree_action_ = nullptr;
  QAction* map_action_ = nullptr;  ///< enabled when the project has a ground map
  QMenu* recent_menu_ = nullptr;
  QMenu* stage_menu_ = nullptr;
  QPlainTextEdit* log_ = nullptr;
  QProgressBar* progress_bar_ = nullptr;
  QPushButton* cancel_button_ = nullptr;
  StageRunner* runner_ = nullptr;
};

}  // namespace semap::ui
