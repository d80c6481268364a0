#include "ui/label_view.h"

#include <QKeyEvent>
#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace semap::ui {

namespace {

constexpr double kMaxZoom = 40;  // frame pixels 40 screen pixels wide

const char* const kHelp[] = {
    "B brush   E eraser   P polygon   S superpixel   F flood   I eyedropper",
    "T take from (brush)   Shift+T take from (polygon)   source: prediction | gt",
    "1-9, 0  class   N new instance   [ ]  brush size (or Shift + wheel)",
    "polygon: click vertices, Enter or double-click closes, Backspace drops one",
    "Ctrl+Z undo   Ctrl+Shift+Z redo   Ctrl+S save (also on frame change, every 30 s)",
    "D frame done   Ctrl+N next unfinished frame   Left / Right  frame",
    "wheel zoom   right-drag pan   0.5x..40x   Home fit   F1 this help",
};

QRgb InstanceColor(int id) {
  // Well-spread hues for consecutive ids (golden ratio), full saturation.
  const double hue = std::fmod(id * 0.618033988749895, 1.0);
  return QColor::fromHsvF(hue, 0.85, 0.95).rgb();
}

}  // namespace

LabelView::LabelView(Workspace& workspace, QWidget* parent)
    : QWidget(parent), workspace_(workspace) {
  setMinimumSize(200, 80);
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
  setMouseTracking(true);  // the brush circle follows the cursor
  setFocusPolicy(Qt::StrongFocus);
  connect(&workspace_, &Workspace::AnnotationChanged, this, [this] {
    if (AnnotationSession* s = workspace_.annotation()) {
      connect(s, &AnnotationSession::FrameOpened, this, &LabelView::OnFrameOpened);
      connect(s, &AnnotationSession::Changed, this, &LabelView::Recompose);
      if (s->index() >= 0) OnFrameOpened();
    }
  });
}

void LabelView::SetOptions(const LabelViewOptions& options) {
  options_ = options;
  if (!image_.isNull()) Recompose(image_.rect());
}

void LabelView::OnFrameOpened() {
  const AnnotationSession* s = workspace_.annotation();
  if (s == nullptr) return;
  cv::Mat rgba;
  cv::cvtColor(s->image(), rgba, cv::COLOR_BGR2BGRA);  // QImage RGB32 is B, G, R, A in memory
  image_ =
      QImage(rgba.data, rgba.cols, rgba.rows, static_cast<int>(rgba.step), QImage::Format_RGB32)
          .copy();
  if (composed_.size() != image_.size()) fitted_ = false;
  composed_ = image_.copy();
  if (!fitted_) Fit();
  Recompose(image_.rect());
}

void LabelView::Fit() {
  if (image_.isNull() || width() <= 0 || height() <= 0) return;
  zoom_ = std::min(static_cast<double>(width()) / image_.width(),
                   static_cast<double>(height()) / image_.height());
  origin_ =
      QPointF((width() - zoom_ * image_.width()) / 2, (height() - zoom_ * image_.height()) / 2);
  fitted_ = true;
  update();
}

void LabelView::ShowHelp(bool on) {
  help_ = on;
  update();
}

QPointF LabelView::ToScreen(const cv::Point2d& p) const {
  return origin_ + QPointF((p.x + 0.5) * zoom_, (p.y + 0.5) * zoom_);
}

cv::Point2d LabelView::ToFrame(const QPointF& s) const {
  return {(s.x() - origin_.x()) / zoom_ - 0.5, (s.y() - origin_.y()) / zoom_ - 0.5};
}

QRect LabelView::ScreenRect(const QRect& r) const {
  const QPointF a = origin_ + QPointF(r.left() * zoom_, r.top() * zoom_);
  const QPointF b = origin_ + QPointF((r.right() + 1) * zoom_, (r.bottom() + 1) * zoom_);
  return QRectF(a, b).toAlignedRect().adjusted(-1, -1, 1, 1);
}

void LabelView::Recompose(const QRect& changed) {
  const AnnotationSession* s = workspace_.annotation();
  if (s == nullptr || image_.isNull()) return;
  const QRect rect = changed.adjusted(-1, -1, 1, 1) & image_.rect();
  if (rect.isEmpty()) return;
  const cv::Mat& labels = s->annotation().labels;
  const cv::Mat& instances = s->annotation().instances;
  const cv::Mat* prediction = s->Source("prediction");
  const LabelSet& set = s->labels();
  const int void_id = set.has_void() ? set.void_id() : 255;
  std::array<QRgb, 256> palette{};
  for (int id = 0; id < 256; ++id) {
    const Rgb c = set.IsClass(id) ? set.at(id).color : Rgb{0, 0, 0};
    palette[id] = qRgb(c[0], c[1], c[2]);
  }
  const int a = static_cast<int>(std::lround(options_.opacity * 256));
  const int w = labels.cols, h = labels.rows;
  for (int y = rect.top(); y <= rect.bottom(); ++y) {
    const auto* src = reinterpret_cast<const QRgb*>(image_.constScanLine(y));
    auto* dst = reinterpret_cast<QRgb*>(composed_.scanLine(y));
    const std::uint8_t* row = labels.ptr<std::uint8_t>(y);
    const std::uint8_t* below = y + 1 < h ? labels.ptr<std::uint8_t>(y + 1) : nullptr;
    const std::uint16_t* inst = instances.ptr<std::uint16_t>(y);
    const std::uint16_t* inst_below = y + 1 < h ? instances.ptr<std::uint16_t>(y + 1) : nullptr;
    const std::uint8_t* predicted =
        prediction != nullptr ? prediction->ptr<std::uint8_t>(y) : nullptr;
    for (int x = rect.left(); x <= rect.right(); ++x) {
      const int id = row[x];
      QRgb out = src[x];
      if (id != void_id) {
        const QRgb c = options_.instances && inst[x] != 0 ? InstanceColor(inst[x]) : palette[id];
        out = qRgb((qRed(c) * a + qRed(out) * (256 - a)) >> 8,
                   (qGreen(c) * a + qGreen(out) * (256 - a)) >> 8,
                   (qBlue(c) * a + qBlue(out) * (256 - a)) >> 8);
      }
      if (options_.outline) {
        bool edge = (x + 1 < w && row[x + 1] != id) || (below != nullptr && below[x] != id);
        if (options_.instances) {
          edge = edge || (x + 1 < w && inst[x + 1] != inst[x]) ||
                 (inst_below != nullptr && inst_below[x] != inst[x]);
        }
        if (edge) out = qRgb(255, 255, 255);
      }
      if (options_.disagreement && predicted != nullptr && id != void_id && predicted[x] != id) {
        out = qRgb((qRed(out) + 255) / 2, qGreen(out) / 2, (qBlue(out) + 255) / 2);
      }
      dst[x] = out;
    }
  }
  update(ScreenRect(rect));
}

void LabelView::paintEvent(QPaintEvent* event) {
  QPainter painter(this);
  painter.fillRect(event->rect(), QColor(32, 34, 38));
  if (composed_.isNull()) {
    painter.setPen(Qt::lightGray);
    painter.drawText(rect(), Qt::AlignCenter, "no frame to label");
    return;
  }
  // Only the frame pixels the repaint needs, scaled without smoothing: labels are classes.
  const cv::Point2d a = ToFrame(event->rect().topLeft()), b = ToFrame(event->rect().bottomRight());
  const QRect source =
      QRect(
          QPoint(static_cast<int>(std::floor(a.x + 0.5)), static_cast<int>(std::floor(a.y + 0.5))),
          QPoint(static_cast<int>(std::ceil(b.x + 0.5)), static_cast<int>(std::ceil(b.y + 0.5)))) &
      composed_.rect();
  if (!source.isEmpty()) {
    const QRectF target(origin_ + QPointF(source.left() * zoom_, source.top() * zoom_),
                        QSizeF(source.width() * zoom_, source.height() * zoom_));
    painter.drawImage(target, composed_, source);
  }
  // The tool's preview.
  const ToolPreview preview = workspace_.tool().Preview();
  painter.setRenderHint(QPainter::Antialiasing);
  if (!preview.path.empty()) {
    QPainterPath path(ToScreen(preview.path.front()));
    for (size_t i = 1; i < preview.path.size(); ++i) path.lineTo(ToScreen(preview.path[i]));
    if (preview.closed) path.closeSubpath();
    painter.setPen(QPen(Qt::black, 3));
    painter.drawPath(path);
    painter.setPen(QPen(QColor(255, 230, 26), 1.5));
    painter.drawPath(path);
    for (size_t i = 0; i + 1 < preview.path.size() || (i == 0 && preview.path.size() == 1); ++i) {
      painter.drawEllipse(ToScreen(preview.path[i]), 3, 3);
    }
  }
  if (preview.cursor && preview.radius > 0) {
    const double r = std::max(2.0, preview.radius * zoom_);
    painter.setPen(QPen(Qt::black, 3));
    painter.drawEllipse(ToScreen(*preview.cursor), r, r);
    painter.setPen(QPen(Qt::white, 1.5));
    painter.drawEllipse(ToScreen(*preview.cursor), r, r);
  }
  if (help_) {
    const QFontMetrics metrics(font());
    const int line = metrics.height() + 2;
    const QRect box(12, 12, width() - 24, line * static_cast<int>(std::size(kHelp)) + 16);
    painter.fillRect(box, QColor(0, 0, 0, 200));
    painter.setPen(Qt::white);
    for (size_t i = 0; i < std::size(kHelp); ++i) {
      painter.drawText(box.left() + 10, box.top() + 8 + line * static_cast<int>(i + 1) - 4,
                       kHelp[i]);
    }
  }
}

void LabelView::resizeEvent(QResizeEvent*) {
  if (!image_.isNull()) Fit();
}

void LabelView::Forward(QMouseEvent* event, ImageInput::Type type) {
  ImageInput input;
  input.type = type;
  input.pixel = ToFrame(event->localPos());
  input.left = (event->buttons() | event->button()) & Qt::LeftButton;
  input.shift = event->modifiers() & Qt::ShiftModifier;
  input.control = event->modifiers() & Qt::ControlModifier;
  workspace_.tool().OnImage(input);
  update();  // the preview follows
}

void LabelView::mousePressEvent(QMouseEvent* event) {
  setFocus();
  if (event->button() == Qt::RightButton || event->button() == Qt::MiddleButton) {
    panning_ = true;
    pan_from_ = event->pos();
    return;
  }
  Forward(event, ImageInput::Type::kPress);
}

void LabelView::mouseMoveEvent(QMouseEvent* event) {
  if (panning_) {
    origin_ += event->pos() - pan_from_;
    pan_from_ = event->pos();
    update();
    return;
  }
  Forward(event, ImageInput::Type::kMove);
}

void LabelView::mouseReleaseEvent(QMouseEvent* event) {
  if (panning_ && event->button() != Qt::LeftButton) {
    panning_ = false;
    return;
  }
  Forward(event, ImageInput::Type::kRelease);
}

void LabelView::mouseDoubleClickEvent(QMouseEvent* event) {
  Forward(event, ImageInput::Type::kDoubleClick);
}

void LabelView::wheelEvent(QWheelEvent* event) {
  const int steps = event->angleDelta().y() / 120;
  if (steps == 0) return;
  if (event->modifiers() & Qt::ShiftModifier) {
    workspace_.label_tools().Grow(steps);
    update();
    return;
  }
  // Zoom about the cursor: the frame point under it stays under it.
  const QPointF at = event->position();
  const cv::Point2d under = ToFrame(at);
  const double fit = image_.isNull() ? 1.0
                                     : std::min(static_cast<double>(width()) / image_.width(),
                                                static_cast<double>(height()) / image_.height());
  zoom_ = std::clamp(zoom_ * std::pow(1.25, steps), std::min(0.5, fit), kMaxZoom);
  origin_ = at - QPointF((under.x + 0.5) * zoom_, (under.y + 0.5) * zoom_);
  update();
}

void LabelView::keyPressEvent(QKeyEvent* event) {
  if (workspace_.tool().OnKey(event->key(), (event->modifiers() & Qt::ShiftModifier) != 0)) {
    update();
    return;
  }
  switch (event->key()) {
    case Qt::Key_Home:
      Fit();
      return;
    case Qt::Key_F1:
    case Qt::Key_Question:
      ShowHelp(!help_);
      return;
    default:
      QWidget::keyPressEvent(event);
  }
}

}  // namespace semap::ui
