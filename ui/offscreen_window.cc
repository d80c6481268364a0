#include "ui/offscreen_window.h"

#include <vtkNew.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkUnsignedCharArray.h>

#include <cstdlib>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace semap::ui {

void RequireXServer() {
  const char* display = std::getenv("DISPLAY");
  if (display == nullptr || *display == '\0') {
    throw Error(
        "offscreen rendering needs an X server (DISPLAY is not set): run under "
        "xvfb-run -a -s \"-screen 0 1920x1080x24\" semap ...");
  }
}

void CheckRenderSize(cv::Size size) {
  if (size.width < 16 || size.height < 16 || size.width > 8192 || size.height > 8192) {
    throw Error("render size " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                " is outside 16x16..8192x8192");
  }
}

cv::Mat ReadWindowPixels(vtkRenderWindow* window, cv::Size size) {
  const int w = size.width, h = size.height;
  vtkNew<vtkUnsignedCharArray> pixels;
  window->GetPixelData(0, 0, w - 1, h - 1, /*front=*/0, pixels);
  cv::Mat rgb(h, w, CV_8UC3);
  std::memcpy(rgb.data, pixels->GetPointer(0), static_cast<size_t>(w) * h * 3);
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  cv::flip(bgr, bgr, 0);  // OpenGL rows run bottom to top
  return bgr;
}

struct OffscreenWindow::Impl {
  SceneRenderer* scene = nullptr;
  cv::Size size;
  vtkNew<vtkRenderWindow> window;
};

OffscreenWindow::OffscreenWindow(SceneRenderer& scene, cv::Size size)
    : impl_(std::make_unique<Impl>()) {
  RequireXServer();
  CheckRenderSize(size);
  impl_->scene = &scene;
  impl_->size = size;
  impl_->window->SetOffScreenRendering(1);
  impl_->window->SetMultiSamples(0);  // identical pixels run to run for the render tests
  impl_->window->AddRenderer(scene.renderer());
  impl_->window->SetSize(size.width, size.height);
}

OffscreenWindow::~OffscreenWindow() { impl_->window->RemoveRenderer(impl_->scene->renderer()); }

cv::Mat OffscreenWindow::Render(const ViewCamera& camera) {
  impl_->scene->SetCamera(camera);
  return Render();
}

cv::Mat OffscreenWindow::Render() {
  impl_->scene->renderer()->ResetCameraClippingRange();
  impl_->window->Render();
  return ReadWindowPixels(impl_->window, impl_->size);
}

}  // namespace semap::ui
