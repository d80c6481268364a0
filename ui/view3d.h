#pragma once
// The interactive 3D view: a QVTKOpenGLNativeWidget showing a SceneRenderer. A click (without
// dragging) picks what is under the cursor; a double-click on a camera frustum asks to jump to
// that frame. While the camera moves a large mesh is drawn through its level-of-detail proxy,
// and in full again 300 ms after it stops (SceneRenderer::SetInteractive).

#include <QVTKOpenGLNativeWidget.h>

#include <QPoint>
#include <QTimer>
#include <memory>

#include "ui/scene_renderer.h"

namespace semap::ui {

class View3D : public QVTKOpenGLNativeWidget {
  Q_OBJECT

 public:
  explicit View3D(QWidget* parent = nullptr);
  ~View3D() override;

  SceneRenderer& scene() { return scene_; }
  /// Redraws after the scene changed.
  void Refresh();

 signals:
  void Picked(const semap::ui::ScenePick& pick);
  void CameraDoubleClicked(int frame);

 protected:
  void mousePressEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void mouseDoubleClickEvent(QMouseEvent* event) override;

 private:
  ScenePick PickAt(const QPoint& position);
  void StartInteraction();
  void EndInteraction();

  SceneRenderer scene_;
  QPoint press_position_;
  QTimer still_timer_;
};

}  // namespace semap::ui
