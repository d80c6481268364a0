#include "ui/view3d.h"

#include <vtkCamera.h>
#include <vtkCommand.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkNew.h>
#include <vtkObjectFactory.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>

#include <QKeyEvent>
#include <QMouseEvent>
#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "ui/scene_setup.h"
#include "ui/workspace/view_camera.h"

namespace semap::ui {

// VTK's trackball camera with its rotation replaced by the turntable (ui/workspace/
// view_camera.h): a horizontal drag turns about the vertical, a vertical drag tilts, and the
// road's up stays up; or, looking around, the same about the eye. Pan, zoom and the wheel are
// the trackball's. VTK's own key bindings (w: wireframe, a: move actors, e/q: exit...) are off:
// the view's keys are the window's and the fly keys.
class TurntableStyle : public vtkInteractorStyleTrackballCamera {
 public:
  static TurntableStyle* New();
  vtkTypeMacro(TurntableStyle, vtkInteractorStyleTrackballCamera)

      bool look_around = false;

  void OnChar() override {}

  void Rotate() override {
    vtkRenderWindowInteractor* input = GetInteractor();
    if (CurrentRenderer == nullptr || input == nullptr) return;
    const int* now = input->GetEventPosition();
    const int* before = input->GetLastEventPosition();
    constexpr double kDegreesPerPixel = 0.4;
    vtkCamera* c = CurrentRenderer->GetActiveCamera();
    ViewCamera camera;
    c->GetPosition(camera.position.data());
    c->GetFocalPoint(camera.focal_point.data());
    c->GetViewUp(camera.view_up.data());
    const double azimuth = -kDegreesPerPixel * (now[0] - before[0]);
    const double elevation = kDegreesPerPixel * (now[1] - before[1]);
    camera = look_around ? LookAround(camera, -azimuth, elevation)
                         : Turntable(camera, azimuth, elevation);
    c->SetPosition(camera.position.data());
    c->SetFocalPoint(camera.focal_point.data());
    c->SetViewUp(camera.view_up.data());
    if (AutoAdjustCameraClippingRange) CurrentRenderer->ResetCameraClippingRange();
    input->Render();
  }
};
vtkStandardNewMacro(TurntableStyle)

    View3D::View3D(Workspace& workspace, QWidget* parent)
    : QVTKOpenGLNativeWidget(parent), workspace_(workspace) {
  vtkNew<vtkGenericOpenGLRenderWindow> window;
  setRenderWindow(window);
  window->AddRenderer(scene_.renderer());
  vtkNew<TurntableStyle> style;
  style_ = style;
  style->AddObserver(vtkCommand::StartInteractionEvent, this, &View3D::StartInteraction);
  style->AddObserver(vtkCommand::EndInteractionEvent, this, &View3D::EndInteraction);
  interactor()->SetInteractorStyle(style);
  // A wheel step is a whole interaction: waiting before the full redraw keeps a run of steps
  // on the proxy.
  still_timer_.setSingleShot(true);
  still_timer_.setInterval(300);
  connect(&still_timer_, &QTimer::timeout, this, [this] {
    scene_.SetInteractive(false);
    Refresh();
  });
  connect(&workspace_, &Workspace::Opened, this, [this] {
    ShowWorkspace(workspace_, scene_);
    scene_.HighlightFrame(workspace_.current_frame());
    voxels_by_confidence_ = workspace_.view().octree_by_confidence;
    if (workspace_.model().source() != shown_source_) {
      shown_source_ = workspace_.model().source();
      scene_.ResetCamera();
    }
    Refresh();
  });
  connect(&workspace_, &Workspace::MeshChanged, this, [this] {
    ShowMesh(workspace_, scene_);
    Refresh();
  });
  connect(&workspace_, &Workspace::MeshColorsChanged, this, [this] {
    if (workspace_.mesh()) scene_.SetMeshColors(workspace_.mesh()->colors);
    Refresh();
  });
  connect(&workspace_, &Workspace::VoxelsChanged, this, [this] {
    ShowVoxels(workspace_, scene_);
    Refresh();
  });
  connect(&workspace_, &Workspace::ScanChanged, this, [this] {
    ShowScan(workspace_, scene_);
    Refresh();
  });
  connect(&workspace_, &Workspace::GroundMapChanged, this, [this] {
    ShowGroundMap(workspace_, scene_);
    Refresh();
  });
  // Stepping or playing frames redraws through the proxies, and in full once it pauses.
  connect(&workspace_, &Workspace::MarkersChanged, this, [this] {
    scene_.SetMarkers(workspace_.markers());
    Refresh();
  });
  connect(&workspace_, &Workspace::FrameChanged, this, [this](int frame) {
    scene_.HighlightFrame(frame);
    if (const auto camera = workspace_.FollowCamera()) scene_.SetCamera(*camera);
    scene_.SetInteractive(true);
    Refresh();
    still_timer_.start();
  });
  connect(&workspace_, &Workspace::ViewChanged, this, [this] {
    style_->look_around = workspace_.view().drag_looks_around;
    ShowLayerVisibility(workspace_, scene_);
    if (const auto camera = workspace_.FollowCamera()) scene_.SetCamera(*camera);
    if (workspace_.view().octree_by_confidence != voxels_by_confidence_) {
      voxels_by_confidence_ = workspace_.view().octree_by_confidence;
      ShowVoxels(workspace_, scene_);
    }
    Refresh();
  });
}

void View3D::StartInteraction() {
  still_timer_.stop();
  scene_.SetInteractive(true);
}

void View3D::EndInteraction() { still_timer_.start(); }

View3D::~View3D() { renderWindow()->RemoveRenderer(scene_.renderer()); }

void View3D::Refresh() { renderWindow()->Render(); }

ScenePick View3D::PickAt(const QPoint& position) {
  // VTK's display coordinates are device pixels from the bottom-left corner.
  const double ratio = devicePixelRatioF();
  return scene_.Pick(static_cast<int>(position.x() * ratio),
                     static_cast<int>((height() - 1 - position.y()) * ratio));
}

void View3D::keyPressEvent(QKeyEvent* event) {
  if (workspace_.tool().OnKey(event->key(), (event->modifiers() & Qt::ShiftModifier) != 0)) {
    event->accept();
    return;
  }
  // Flying: W/S forward and back, A/D right and left, E/Q up and down (forward, right, up);
  // Shift: five times as far. Held keys repeat; the scene draws through its proxies meanwhile.
  static constexpr std::pair<int, std::array<double, 3>> kFlyKeys[] = {
      {Qt::Key_W, {1, 0, 0}},  {Qt::Key_S, {-1, 0, 0}}, {Qt::Key_D, {0, 1, 0}},
      {Qt::Key_A, {0, -1, 0}}, {Qt::Key_E, {0, 0, 1}},  {Qt::Key_Q, {0, 0, -1}}};
  const auto* fly = std::find_if(std::begin(kFlyKeys), std::end(kFlyKeys),
                                 [&](const auto& k) { return k.first == event->key(); });
  if (fly == std::end(kFlyKeys)) {
    QVTKOpenGLNativeWidget::keyPressEvent(event);
    return;
  }
  const auto [forward, right, up] = fly->second;
  event->accept();
  if (workspace_.view().follow != CameraFollow::kFree) {
    workspace_.Report("the camera follows the frames: View > Camera follows > Nothing to fly");
    return;
  }
  const ViewCamera camera = scene_.GetCamera();
  const double step = FlyStep(camera) * ((event->modifiers() & Qt::ShiftModifier) ? 5 : 1);
  StartInteraction();
  scene_.SetCamera(Fly(camera, forward * step, right * step, up * step));
  Refresh();
  EndInteraction();
}

bool View3D::ToolInput(SceneInput::Type type, QMouseEvent* event) {
  const double ratio = devicePixelRatioF();
  SceneInput input;
  input.type = type;
  input.pixel = cv::Point2d(event->pos().x() * ratio, event->pos().y() * ratio);
  input.camera = scene_.GetCamera();
  input.width = static_cast<int>(std::lround(width() * ratio));
  input.height = static_cast<int>(std::lround(height() * ratio));
  input.shift = (event->modifiers() & Qt::ShiftModifier) != 0;
  input.control = (event->modifiers() & Qt::ControlModifier) != 0;
  const bool used = workspace_.tool().OnSceneInput(input);
  if (used) {  // a tool that ignores the button leaves the view to the camera, undrawn
    scene_.SetOverlay(workspace_.tool().ScenePreview(), input.height);
    Refresh();
  }
  return used;
}

bool View3D::event(QEvent* event) {
  // VTK's widget hands mouse events to the camera in event(), before the mouse handlers: a tool
  // that takes the left button must get them here first.
  const QEvent::Type type = event->type();
  if (type != QEvent::MouseButtonPress && type != QEvent::MouseMove &&
      type != QEvent::MouseButtonRelease) {
    return QVTKOpenGLNativeWidget::event(event);
  }
  auto* mouse = static_cast<QMouseEvent*>(event);
  if (tool_drag_) {
    if (type == QEvent::MouseMove) ToolInput(SceneInput::Type::kMove, mouse);
    if (type == QEvent::MouseButtonRelease && mouse->button() == Qt::LeftButton) {
      tool_drag_ = false;
      ToolInput(SceneInput::Type::kRelease, mouse);
    }
    return true;
  }
  if (type == QEvent::MouseButtonPress && mouse->button() == Qt::LeftButton) {
    press_position_ = mouse->pos();
    if (ToolInput(SceneInput::Type::kPress, mouse)) {
      tool_drag_ = true;
      return true;
    }
    if (workspace_.mesh_annotation() != nullptr && (mouse->modifiers() & Qt::ControlModifier)) {
      // While labelling the mesh, Ctrl + left drag turns the view as a plain left drag does.
      QMouseEvent plain(type, mouse->localPos(), mouse->windowPos(), mouse->screenPos(),
                        mouse->button(), mouse->buttons(), Qt::NoModifier);
      return QVTKOpenGLNativeWidget::event(&plain);
    }
  }
  return QVTKOpenGLNativeWidget::event(event);
}

void View3D::mousePressEvent(QMouseEvent* event) {
  press_position_ = event->pos();
  QVTKOpenGLNativeWidget::mousePressEvent(event);
}

void View3D::mouseReleaseEvent(QMouseEvent* event) {
  QVTKOpenGLNativeWidget::mouseReleaseEvent(event);
  // A release far from the press ends a rotation, not a click.
  if (event->button() == Qt::LeftButton &&
      (event->pos() - press_position_).manhattanLength() <= 3) {
    workspace_.tool().OnScenePick(PickAt(event->pos()));
  }
}

void View3D::mouseDoubleClickEvent(QMouseEvent* event) {
  const ScenePick pick = PickAt(event->pos());
  if (pick.kind == ScenePick::Kind::kCamera) {
    workspace_.SetFrame(pick.frame);
    return;
  }
  QVTKOpenGLNativeWidget::mouseDoubleClickEvent(event);
}

}  // namespace semap::ui
