#include "ui/image_view.h"

#include <QMouseEvent>
#include <QPainter>
#include <algorithm>
#include <opencv2/imgproc.hpp>

namespace semap::ui {

ImageView::ImageView(Workspace& workspace, QWidget* parent)
    : QWidget(parent), workspace_(workspace) {
  setMinimumSize(200, 80);
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
  SetImage({}, "no images");
  connect(&workspace_, &Workspace::Opened, this, &ImageView::ShowFrame);
  connect(&workspace_, &Workspace::FrameChanged, this, &ImageView::ShowFrame);
  connect(&workspace_, &Workspace::ViewChanged, this, &ImageView::ShowFrame);
}

void ImageView::ShowFrame() {
  if (workspace_.frame() == nullptr) {
    SetImage({}, QString::fromStdString(workspace_.frame_error()));
    return;
  }
  SetImage(workspace_.ComposedFrame(), "this dataset has no images");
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
  const QRect target = TargetRect();
  painter.drawImage(target, image_);
  // Scene editing: the selected instance's outline over the (left) frame.
  if (const SceneEditSession* session = workspace_.scene_edit()) {
    const double scale = static_cast<double>(target.width()) / std::max(1, image_.width());
    painter.setRenderHint(QPainter::Antialiasing);
    for (const std::vector<cv::Point>& contour :
         session->SelectionOutline(workspace_.current_frame())) {
      QPolygonF polygon;
      for (const cv::Point& p : contour) {
        polygon << QPointF(target.x() + (p.x + 0.5) * scale, target.y() + (p.y + 0.5) * scale);
      }
      painter.setPen(QPen(Qt::black, 4));
      painter.drawPolygon(polygon);
      painter.setPen(QPen(QColor(255, 214, 0), 2));
      painter.drawPolygon(polygon);
    }
  }
}

void ImageView::Forward(QMouseEvent* event, ImageInput::Type type) {
  const QRect target = TargetRect();
  if (!target.contains(event->pos()) && type == ImageInput::Type::kPress) return;
  const double scale = static_cast<double>(image_.width()) / std::max(1, target.width());
  const cv::Point composite(static_cast<int>((event->pos().x() - target.x()) * scale),
                            static_cast<int>((event->pos().y() - target.y()) * scale));
  const auto pixel = workspace_.FramePixelAt(composite);
  if (!pixel) return;
  ImageInput input;
  input.type = type;
  input.pixel = cv::Point2d(pixel->x, pixel->y);
  input.left = (event->buttons() | event->button()) & Qt::LeftButton;
  input.shift = event->modifiers() & Qt::ShiftModifier;
  input.control = event->modifiers() & Qt::ControlModifier;
  workspace_.tool().OnImage(input);
}

void ImageView::mousePressEvent(QMouseEvent* event) { Forward(event, ImageInput::Type::kPress); }

void ImageView::mouseMoveEvent(QMouseEvent* event) { Forward(event, ImageInput::Type::kMove); }

void ImageView::mouseReleaseEvent(QMouseEvent* event) {
  Forward(event, ImageInput::Type::kRelease);
}

void ImageView::mouseDoubleClickEvent(QMouseEvent* event) {
  Forward(event, ImageInput::Type::kDoubleClick);
}

}  // namespace semap::ui
