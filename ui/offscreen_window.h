#pragma once
// Renders a SceneRenderer into pixels without showing a window (batch use, render tests).
// VTK's X11 OpenGL window needs an X server even offscreen: run under `xvfb-run -a`.

#include <memory>
#include <opencv2/core/mat.hpp>

#include "ui/scene_renderer.h"
#include "ui/workspace/view_camera.h"

class vtkRenderWindow;

namespace semap::ui {

/// Throws semap::Error saying how to get an X server when DISPLAY is unset (VTK aborts then).
void RequireXServer();
/// Throws semap::Error for a size outside 16x16..8192x8192.
void CheckRenderSize(cv::Size size);
/// What `window` (of `size`) last rendered, BGR, top row first.
cv::Mat ReadWindowPixels(vtkRenderWindow* window, cv::Size size);

class OffscreenWindow {
 public:
  /// Throws what RequireXServer and CheckRenderSize throw.
  OffscreenWindow(SceneRenderer& scene, cv::Size size);
  ~OffscreenWindow();
  OffscreenWindow(const OffscreenWindow&) = delete;
  OffscreenWindow& operator=(const OffscreenWindow&) = delete;

  /// The scene through `camera`, BGR, size() pixels.
  cv::Mat Render(const ViewCamera& camera);
  /// The scene through its current camera.
  cv::Mat Render();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace semap::ui
