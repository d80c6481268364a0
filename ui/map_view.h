#pragma once
// The overhead view (2D): the workspace's ground map seen from above (world x to the right, z up
// the screen, as map.png) with the trajectory and the vehicle's position and heading at the
// current frame on top. A click near the trajectory moves to that frame; every click hands the
// ground point to the workspace's tool (a map cell pick).

#include <QImage>
#include <QWidget>
#include <vector>

#include "core/pose.h"
#include "ui/workspace/ground_map_layer.h"
#include "ui/workspace/workspace.h"

namespace semap::ui {

class MapView : public QWidget {
  Q_OBJECT

 public:
  explicit MapView(Workspace& workspace, QWidget* parent = nullptr);
  void SetTrajectory(const std::vector<Pose>& world_from_cam);
  /// The map drawn beneath the trajectory (nullptr: none); the view keeps no pointer to it.
  void SetGroundMap(const GroundMapLayer* layer);
  void SetCurrentFrame(int frame);

 protected:
  void paintEvent(QPaintEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;

 private:
  QPointF ToScreen(double x, double z) const;
  QPointF ToScreen(const Vec3& world) const { return ToScreen(world.x(), world.z()); }
  double Scale() const;
  void UpdateBounds();

  Workspace& workspace_;
  std::vector<Pose> poses_;
  QImage map_;  ///< ARGB, unobserved cells transparent
  MapGeoreference map_grid_;
  int current_ = -1;
  double min_x_ = 0, max_x_ = 1, min_z_ = 0, max_z_ = 1;
};

}  // namespace semap::ui
