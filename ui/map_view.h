#pragma once
// The overhead view (2D): the workspace's ground map seen from above (world x to the right, z up
// the screen, as map.png) with the trajectory and the vehicle's position and heading at the
// current frame on top. A click near the trajectory moves to that frame; every click hands the
// ground point to the workspace's tool (a map cell pick) and marks it. The wheel zooms about
// the cursor, a drag pans, a double-click fits the whole drive again; a scale bar shows metres.

#include <QImage>
#include <QWidget>
#include <optional>
#include <vector>

#include "core/pose.h"
#include "ui/workspace/ground_map_layer.h"
#include "ui/workspace/workspace.h"

namespace semap::ui {

class MapView : public QWidget {
  Q_OBJECT

 public:
  explicit MapView(Workspace& workspace, QWidget* parent = nullptr);
  /// The trajectory, drawn as one line per piece ([first, end) frames: an area's drives).
  void SetTrajectory(const std::vector<Pose>& world_from_cam,
                     std::vector<std::pair<int, int>> pieces);
  /// The map drawn beneath the trajectory (nullptr: none); the view keeps no pointer to it.
  void SetGroundMap(const GroundMapLayer* layer);
  void SetCurrentFrame(int frame);

  /// Screen pixels per metre, and the world (x, z) under a screen point.
  double Scale() const;
  Eigen::Vector2d ToWorld(const QPointF& screen) const;
  /// The screen point of the world point (x, z), or of a camera centre.
  QPointF ToScreen(double x, double z) const;
  QPointF ToScreen(const Vec3& world) const { return ToScreen(world.x(), world.z()); }
  /// The ground point of the last click, if any (marked in the view).
  const std::optional<Eigen::Vector2d>& picked() const { return picked_; }
  /// Whether the world's labels from above are drawn instead of the map (ViewState).
  bool showing_truth() const { return showing_truth_; }
  /// The scale bar: a round length (1, 2 or 5 times a power of ten metres) near 100 pixels.
  static double ScaleBarMetres(double pixels_per_metre);

 protected:
  void paintEvent(QPaintEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void mouseDoubleClickEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;

 private:
  /// A click (press and release without dragging): the cell, and the frame near it.
  void Click(const QPointF& at);
  void UpdateBounds();

  Workspace& workspace_;
  std::vector<Pose> poses_;
  std::vector<std::pair<int, int>> pieces_;  ///< the trajectory's drives
  QImage map_;                               ///< ARGB, unobserved cells transparent
  bool showing_truth_ = false;               ///< map_ is the world's truth from above
  MapGeoreference map_grid_;
  int current_ = -1;
  double min_x_ = 0, max_x_ = 1, min_z_ = 0, max_z_ = 1;
  double zoom_ = 1;                      ///< over the scale that fits the bounds
  Eigen::Vector2d pan_ = {0, 0};         ///< of the centre from the bounds' centre, metres
  std::optional<QPointF> press_, last_;  ///< of a left-button drag
  bool dragged_ = false;
  std::optional<Eigen::Vector2d> picked_;  ///< world (x, z) of the last click
};

}  // namespace semap::ui
