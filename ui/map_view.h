#pragma once
// The overhead view (2D): the trajectory seen from above (world x to the right, z up the
// screen) with the vehicle's position and heading at the current frame. The overhead map
// stage's raster goes underneath once that stage exists (SceneModel::map_file()).

#include <QWidget>
#include <vector>

#include "core/pose.h"

namespace semap::ui {

class MapView : public QWidget {
  Q_OBJECT

 public:
  explicit MapView(QWidget* parent = nullptr);
  void SetTrajectory(const std::vector<Pose>& world_from_cam);
  void SetCurrentFrame(int frame);

 signals:
  /// The frame whose camera centre is nearest a click.
  void FrameClicked(int frame);

 protected:
  void paintEvent(QPaintEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;

 private:
  QPointF ToScreen(const Vec3& world) const;

  std::vector<Pose> poses_;
  int current_ = -1;
  double min_x_ = 0, max_x_ = 1, min_z_ = 0, max_z_ = 1;
};

}  // namespace semap::ui
