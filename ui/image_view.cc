#include "ui/image_view.h"

#include <QMouseEvent>
#include <QPainter>
#include <opencv2/imgproc.hpp>

namespace semap::ui {

ImageView::ImageView(QWidget* parent) : QWidget(parent) {
  setMinimumSize(200, 80);
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
}

void ImageView::SetImage(const cv::Mat& image, const QString& placeholder) {
  placeholder_ = placeholder;
  if (image.empty()) {
    image_ = QImage();
  } else {
    cv::Mat rgb;
    cv::cvtColor(image, rgb, image.channels() == 1 ? cv::COLOR_GRAY2RGB : cv::COLOR_BGR2RGB);
    image_ = QImage(rgb.data, rgb.cols, rgb.rows, static_cast<int>(rgb.step),
                    QImage::Format_RGB888)
                 .copy();  // QImage does not own rgb's pixels
  }
  update();
}

QRect ImageView::TargetRect() const {
  if (image_.isNull()) return {};
  const QSize size = image_.size().scaled(this->size(), Qt::KeepAspectRatio);
  return QRect(QPoint((width() - size.width()) / 2, (height() - size.height()) / 2), size);
}

void ImageView::paintEvent(QPaintEvent*) {
  QPainter painter(this);
  painter.fillRect(rect(), QColor(32, 34, 38));
  if (image_.isNull()) {
    painter.setPen(Qt::lightGray);
    painter.drawText(rect(), Qt::AlignCenter, placeholder_);
    return;
  }
  painter.setRenderHint(QPainter::SmoothPixmapTransform);
  painter.drawImage(TargetRect(), image_);
}

void ImageView::mousePressEvent(QMouseEvent* event) {
  const QRect target = TargetRect();
  if (!target.contains(event->pos())) return;
  const double scale = static_cast<double>(image_.width()) / target.width();
  emit PixelClicked(QPoint(static_cast<int>((event->pos().x() - target.x()) * scale),
                           static_cast<int>((event->pos().y() - target.y()) * scale)));
}

}  // namespace semap::ui
