#pragma once
// The image view: the workspace's current frame composed with its view options
// (Workspace::ComposedFrame), scaled to fit; pointer input goes to the workspace's tool at the
// frame pixel under it.

#include <QImage>
#include <QWidget>
#include <opencv2/core/mat.hpp>

#include "ui/workspace/workspace.h"

namespace semap::ui {

class ImageView : public QWidget {
  Q_OBJECT

 public:
  explicit ImageView(Workspace& workspace, QWidget* parent = nullptr);
  /// BGR or grayscale; an empty Mat shows `placeholder`.
  void SetImage(const cv::Mat& image, const QString& placeholder = {});

 protected:
  void paintEvent(QPaintEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void mouseDoubleClickEvent(QMouseEvent* event) override;

 private:
  QRect TargetRect() const;
  /// Recomposes the frame from the workspace.
  void ShowFrame();
  /// Hands the event to the workspace's tool at the frame pixel under it.
  void Forward(QMouseEvent* event, ImageInput::Type type);

  Workspace& workspace_;
  QImage image_;
  QString placeholder_;
};

}  // namespace semap::ui
