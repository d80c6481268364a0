#pragma once
// Renders a SceneRenderer into pixels without showing a window (batch use, render tests).
// VTK's X11 OpenGL window needs an X server even offscreen: run under `xvfb-run -a`.

#include <memory>
#include <opencv2/core/mat.hpp>

#include "ui/scene_renderer.h"
#include "ui/workspace/view_camera.h"

namespace semap::ui {

class OffscreenWindow {
 public:
  /// Throws semap::Error saying how to get an X server when DISPLAY is unset.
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
