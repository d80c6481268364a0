#include "ui/map_view.h"

#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <algorithm>
#include <limits>

namespace semap::ui {

MapView::MapView(QWidget* parent) : QWidget(parent) { setMinimumSize(160, 160); }

void MapView::SetTrajectory(const std::vector<Pose>& world_from_cam) {
  poses_ = world_from_cam;
  min_x_ = min_z_ = std::numeric_limits<double>::infinity();
  max_x_ = max_z_ = -std::numeric_limits<double>::infinity();
  for (const Pose& pose : poses_) {
    min_x_ = std::min(min_x_, pose.translation().x());
    max_x_ = std::max(max_x_, pose.translation().x());
    min_z_ = std::min(min_z_, pose.translation().z());
    max_z_ = std::max(max_z_, pose.translation().z());
  }
  // 10 m of margin so that a straight drive is not a degenerate box.
  min_x_ -= 10, max_x_ += 10, min_z_ -= 10, max_z_ += 10;
  current_ = std::min(current_, static_cast<int>(poses_.size()) - 1);
  update();
}

void MapView::SetCurrentFrame(int frame) {
  current_ = frame;
  update();
}

QPointF MapView::ToScreen(const Vec3& world) const {
  const double scale =
      std::min((width() - 20) / (max_x_ - min_x_), (height() - 20) / (max_z_ - min_z_));
  const double cx = 0.5 * (min_x_ + max_x_), cz = 0.5 * (min_z_ + max_z_);
  return {width() / 2.0 + (world.x() - cx) * scale, height() / 2.0 - (world.z() - cz) * scale};
}

void MapView::paintEvent(QPaintEvent*) {
  QPainter painter(this);
  painter.setRenderHint(QPainter::Antialiasing);
  painter.fillRect(rect(), QColor(32, 34, 38));
  if (poses_.empty()) {
    painter.setPen(Qt::lightGray);
    painter.drawText(rect(), Qt::AlignCenter, "no trajectory");
    return;
  }
  QPainterPath path(ToScreen(poses_.front().translation()));
  for (const Pose& pose : poses_) path.lineTo(ToScreen(pose.translation()));
  painter.setPen(QPen(QColor(255, 140, 26), 2));
  painter.drawPath(path);
  if (current_ >= 0 && current_ < static_cast<int>(poses_.size())) {
    const Pose& pose = poses_[current_];
    const QPointF at = ToScreen(pose.translation());
    const QPointF ahead = ToScreen(pose.translation() + 4.0 * pose.linear().col(2));
    painter.setPen(QPen(QColor(255, 230, 26), 3));
    painter.drawLine(at, ahead);
    painter.setBrush(QColor(255, 230, 26));
    painter.drawEllipse(at, 5, 5);
  }
  painter.setPen(Qt::lightGray);
  painter.drawText(rect().adjusted(6, 4, -6, -4), Qt::AlignLeft | Qt::AlignBottom,
                   QString("x right, z up; %1 x %2 m")
                       .arg(max_x_ - min_x_, 0, 'f', 0)
                       .arg(max_z_ - min_z_, 0, 'f', 0));
}

void MapView::mousePressEvent(QMouseEvent* event) {
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < poses_.size(); ++i) {
    const QPointF d = ToScreen(poses_[i].translation()) - event->pos();
    const double dist = QPointF::dotProduct(d, d);
    if (dist < best_d) best_d = dist, best = static_cast<int>(i);
  }
  if (best >= 0 && best_d < 400) emit FrameClicked(best);  // within 20 px
}

}  // namespace semap::ui
