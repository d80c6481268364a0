#include "ui/map_view.h"

#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>
#include <limits>

namespace semap::ui {

MapView::MapView(Workspace& workspace, QWidget* parent) : QWidget(parent), workspace_(workspace) {
  setMinimumSize(160, 160);
  connect(&workspace_, &Workspace::Opened, this, [this] {
    SetTrajectory(workspace_.model().trajectory(), workspace_.model().TrajectoryPieces());
    SetCurrentFrame(workspace_.current_frame());
  });
  connect(&workspace_, &Workspace::GroundMapChanged, this,
          [this] { SetGroundMap(workspace_.ground_map()); });
  connect(&workspace_, &Workspace::ViewChanged, this, [this] {
    if (workspace_.view().overhead_truth != showing_truth_) SetGroundMap(workspace_.ground_map());
  });
  connect(&workspace_, &Workspace::FrameChanged, this, &MapView::SetCurrentFrame);
}

void MapView::SetTrajectory(const std::vector<Pose>& world_from_cam,
                            std::vector<std::pair<int, int>> pieces) {
  poses_ = world_from_cam;
  pieces_ = std::move(pieces);
  current_ = std::min(current_, static_cast<int>(poses_.size()) - 1);
  UpdateBounds();
}

void MapView::SetGroundMap(const GroundMapLayer* layer) {
  map_ = QImage();
  showing_truth_ = false;
  if (layer != nullptr) {
    showing_truth_ = workspace_.view().overhead_truth && !layer->truth_colors().empty();
    const cv::Mat& bgra = showing_truth_ ? layer->truth_colors() : layer->colors();
    // QImage's ARGB32 is B, G, R, A in memory: the Mat's layout. copy() detaches from the Mat.
    map_ =
        QImage(bgra.data, bgra.cols, bgra.rows, static_cast<int>(bgra.step), QImage::Format_ARGB32)
            .copy();
    map_grid_ = layer->color_grid();
  }
  UpdateBounds();
}

void MapView::UpdateBounds() {
  min_x_ = min_z_ = std::numeric_limits<double>::infinity();
  max_x_ = max_z_ = -std::numeric_limits<double>::infinity();
  for (const Pose& pose : poses_) {
    min_x_ = std::min(min_x_, pose.translation().x());
    max_x_ = std::max(max_x_, pose.translation().x());
    min_z_ = std::min(min_z_, pose.translation().z());
    max_z_ = std::max(max_z_, pose.translation().z());
  }
  if (!map_.isNull()) {
    min_x_ = std::min(min_x_, map_grid_.origin_x);
    max_x_ = std::max(max_x_, map_grid_.origin_x + map_grid_.width * map_grid_.pixel_m);
    min_z_ = std::min(min_z_, map_grid_.origin_z - map_grid_.height * map_grid_.pixel_m);
    max_z_ = std::max(max_z_, map_grid_.origin_z);
  }
  if (min_x_ > max_x_) min_x_ = min_z_ = 0, max_x_ = max_z_ = 1;
  // 10 m of margin so that a straight drive is not a degenerate box.
  min_x_ -= 10, max_x_ += 10, min_z_ -= 10, max_z_ += 10;
  update();
}

void MapView::SetCurrentFrame(int frame) {
  current_ = frame;
  update();
}

double MapView::Scale() const {
  return zoom_ * std::min((width() - 20) / (max_x_ - min_x_), (height() - 20) / (max_z_ - min_z_));
}

QPointF MapView::ToScreen(double x, double z) const {
  const double scale = Scale();
  const double cx = 0.5 * (min_x_ + max_x_) + pan_.x(), cz = 0.5 * (min_z_ + max_z_) + pan_.y();
  return {width() / 2.0 + (x - cx) * scale, height() / 2.0 - (z - cz) * scale};
}

Eigen::Vector2d MapView::ToWorld(const QPointF& screen) const {
  const double scale = Scale();
  const double cx = 0.5 * (min_x_ + max_x_) + pan_.x(), cz = 0.5 * (min_z_ + max_z_) + pan_.y();
  return {cx + (screen.x() - width() / 2.0) / scale, cz - (screen.y() - height() / 2.0) / scale};
}

double MapView::ScaleBarMetres(double pixels_per_metre) {
  const double target = 100 / pixels_per_metre;  // metres in about 100 pixels
  const double power = std::pow(10.0, std::floor(std::log10(target)));
  for (const double step : {5.0, 2.0, 1.0}) {
    if (step * power <= target) return step * power;
  }
  return power;
}

void MapView::paintEvent(QPaintEvent*) {
  QPainter painter(this);
  painter.setRenderHint(QPainter::Antialiasing);
  painter.fillRect(rect(), QColor(32, 34, 38));
  if (poses_.empty() && map_.isNull()) {
    painter.setPen(Qt::lightGray);
    painter.drawText(rect(), Qt::AlignCenter, "no trajectory");
    return;
  }
  if (!map_.isNull()) {
    // Nearest-neighbour scaling: cells are classes, not a photograph.
    const QRectF target(ToScreen(map_grid_.origin_x, map_grid_.origin_z),
                        ToScreen(map_grid_.origin_x + map_grid_.width * map_grid_.pixel_m,
                                 map_grid_.origin_z - map_grid_.height * map_grid_.pixel_m));
    painter.setRenderHint(QPainter::SmoothPixmapTransform, false);
    painter.drawImage(target, map_);
  }
  QPainterPath path;
  for (const auto& [first, end] : pieces_) {
    if (first < 0 || end > static_cast<int>(poses_.size()) || first >= end) continue;
    path.moveTo(ToScreen(poses_[first].translation()));
    for (int i = first + 1; i < end; ++i) path.lineTo(ToScreen(poses_[i].translation()));
  }
  painter.setPen(QPen(QColor(255, 140, 26), 2));
  painter.drawPath(path);
  if (current_ >= 0 && current_ < static_cast<int>(poses_.size())) {
    const Pose& pose = poses_[current_];
    const QPointF at = ToScreen(pose.translation());
    const QPointF ahead = ToScreen(pose.translation() + 4.0 * pose.linear().col(2));
    painter.setPen(QPen(Qt::black, 5));  // outlined: readable over any class colour
    painter.drawLine(at, ahead);
    painter.setPen(QPen(QColor(255, 230, 26), 3));
    painter.drawLine(at, ahead);
    painter.setBrush(QColor(255, 230, 26));
    painter.setPen(QPen(Qt::black, 1.5));
    painter.drawEllipse(at, 5, 5);
  }
  if (picked_) {
    // The picked cell (at least 8 pixels), outlined in black and cyan.
    const double cell = std::max(map_.isNull() ? 0.0 : map_grid_.pixel_m, 8 / Scale());
    const QPointF centre = ToScreen(picked_->x(), picked_->y());
    const double half = 0.5 * cell * Scale();
    const QRectF box(centre - QPointF(half, half), centre + QPointF(half, half));
    painter.setBrush(Qt::NoBrush);
    painter.setPen(QPen(Qt::black, 4));
    painter.drawRect(box);
    painter.setPen(QPen(QColor(0, 230, 255), 2));
    painter.drawRect(box);
  }
  // The scale bar, bottom right.
  const double metres = ScaleBarMetres(Scale());
  const double length = metres * Scale();
  const QPointF end(width() - 12, height() - 14), start = end - QPointF(length, 0);
  painter.setPen(QPen(Qt::black, 5));
  painter.drawLine(start, end);
  painter.setPen(QPen(Qt::white, 2));
  painter.drawLine(start, end);
  painter.drawText(QRectF(start.x() - 20, end.y() - 22, length + 40, 16), Qt::AlignCenter,
                   QString("%1 m").arg(metres));
  if (showing_truth_) {
    painter.setPen(Qt::white);
    painter.drawText(rect().adjusted(6, 4, -6, -4), Qt::AlignLeft | Qt::AlignTop,
                     "the world's labels seen from above, not the map (T: the map)");
  }
  painter.setPen(Qt::lightGray);
  painter.drawText(rect().adjusted(6, 4, -6, -4), Qt::AlignLeft | Qt::AlignBottom,
                   QString("x right, z up; wheel zoom, drag pan, double-click fit%1")
                       .arg(map_.isNull() ? "" : "; click a cell to inspect it"));
}

void MapView::mousePressEvent(QMouseEvent* event) {
  if (event->button() != Qt::LeftButton) return;
  press_ = last_ = event->localPos();
  dragged_ = false;
}

void MapView::mouseMoveEvent(QMouseEvent* event) {
  if (!press_ || !(event->buttons() & Qt::LeftButton)) return;
  const QPointF at = event->localPos();
  if (!dragged_ && (at - *press_).manhattanLength() <= 3) return;
  dragged_ = true;
  const QPointF step = at - *last_;
  pan_ += Eigen::Vector2d(-step.x() / Scale(), step.y() / Scale());
  last_ = at;
  update();
}

void MapView::mouseReleaseEvent(QMouseEvent* event) {
  if (event->button() != Qt::LeftButton || !press_) return;
  if (!dragged_) Click(event->localPos());
  press_.reset();
  last_.reset();
}

void MapView::mouseDoubleClickEvent(QMouseEvent*) {
  zoom_ = 1;
  pan_ = {0, 0};
  update();
}

void MapView::wheelEvent(QWheelEvent* event) {
  // About the cursor: the ground under it stays under it.
  const QPointF at = event->position();
  const Eigen::Vector2d before = ToWorld(at);
  zoom_ = std::clamp(zoom_ * std::pow(1.25, event->angleDelta().y() / 120.0), 0.25, 400.0);
  pan_ += before - ToWorld(at);
  update();
  event->accept();
}

void MapView::Click(const QPointF& at) {
  const Eigen::Vector2d world = ToWorld(at);
  picked_ = world;
  if (const GroundMapLayer* map = workspace_.ground_map()) {
    ScenePick ground;
    ground.kind = ScenePick::Kind::kMapCell;
    ground.point = Vec3(world.x(), map->ground().GroundY(world.x(), world.y()), world.y());
    workspace_.tool().OnScenePick(ground);
  }
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < poses_.size(); ++i) {
    const QPointF d = ToScreen(poses_[i].translation()) - at;
    const double dist = QPointF::dotProduct(d, d);
    if (dist < best_d) best_d = dist, best = static_cast<int>(i);
  }
  if (best >= 0 && best_d < 400) workspace_.SetFrame(best);  // within 20 px
  update();
}

}  // namespace semap::ui
