#pragma once
// The interactive 3D view: a QVTKOpenGLNativeWidget drawing the workspace's layers through a
// SceneRenderer (ui/scene_setup.h) as they change. A click (without dragging) picks what is
// under the cursor and hands it to the workspace's tool; a tool that takes left-button input
// (3D labelling) gets the press, the drag and the release instead of the camera, and its
// outline is drawn over the view. A double-click on a camera frustum
// moves the workspace to that frame. W/A/S/D/E/Q fly the camera. While the camera moves a large
// mesh is drawn through its level-of-detail proxy, and in full again 300 ms after it stops.

#include <QVTKOpenGLNativeWidget.h>

#include <QPoint>
#include <QTimer>
#include <memory>

#include "ui/scene_renderer.h"
#include "ui/workspace/workspace.h"

namespace semap::ui {

class TurntableStyle;

class View3D : public QVTKOpenGLNativeWidget {
  Q_OBJECT

 public:
  explicit View3D(Workspace& workspace, QWidget* parent = nullptr);
  ~View3D() override;

  SceneRenderer& scene() { return scene_; }
  /// Redraws after the scene changed.
  void Refresh();

 protected:
  void keyPressEvent(QKeyEvent* event) override;
  bool event(QEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void mouseDoubleClickEvent(QMouseEvent* event) override;

 private:
  ScenePick PickAt(const QPoint& position);
  /// Hands left-button input to the workspace's tool; whether it took it.
  bool ToolInput(SceneInput::Type type, QMouseEvent* event);
  void StartInteraction();
  void EndInteraction();

  Workspace& workspace_;
  SceneRenderer scene_;
  TurntableStyle* style_ = nullptr;     ///< owned by the interactor
  std::filesystem::path shown_source_;  ///< the camera is reset when another source opens
  bool voxels_by_confidence_ = false;
  QPoint press_position_;
  bool tool_drag_ = false;  ///< the tool took the press: moves and the release are its
  QTimer still_timer_;
};

}  // namespace semap::ui
