#pragma once
// Shows a composed image (image_compose.h) scaled to fit; a click reports the image pixel.

#include <QImage>
#include <QWidget>
#include <opencv2/core/mat.hpp>

namespace semap::ui {

class ImageView : public QWidget {
  Q_OBJECT

 public:
  explicit ImageView(QWidget* parent = nullptr);
  /// BGR or grayscale; an empty Mat shows `placeholder`.
  void SetImage(const cv::Mat& image, const QString& placeholder = {});

 signals:
  /// Pixel of the shown image under a click.
  void PixelClicked(const QPoint& pixel);

 protected:
  void paintEvent(QPaintEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;

 private:
  QRect TargetRect() const;

  QImage image_;
  QString placeholder_;
};

}  // namespace semap::ui
