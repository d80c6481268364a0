#pragma once
// Centrelines of the street network of the synthetic world, and distance queries to them.
// World frame: x right, y down, z forward (KITTI camera convention); the horizontal plane is x-z.

#include <Eigen/Core>
#include <unordered_map>
#include <vector>

#include "core/pose.h"

namespace semap::synth {

/// Horizontal (x, z) coordinates of a world point.
inline Eigen::Vector2d Horizontal(const Vec3& p_world) { return {p_world.x(), p_world.z()}; }

/// The unit horizontal vector to the right of horizontal direction `dir` (x, z), as seen by a
/// camera looking along `dir` with y down.
inline Eigen::Vector2d RightOf(const Eigen::Vector2d& dir) { return {dir.y(), -dir.x()}; }

/// A level frame (y axis straight down) at horizontal point `xz` and height y, whose z axis
/// points along horizontal direction `forward` (x, z; need not be unit).
Pose LevelPose(const Eigen::Vector2d& xz, double y, const Eigen::Vector2d& forward);

/// A polyline in world coordinates parametrised by the arc length s (metres) of its horizontal
/// projection. The y of its points is the height of a camera driving along it (y down).
/// Immutable; safe to share between threads.
class Polyline {
 public:
  Polyline() = default;
  /// Needs at least two points; consecutive points closer than 1 mm horizontally are dropped.
  explicit Polyline(const std::vector<Vec3>& points_in_world);

  double length() const { return arc_.empty() ? 0.0 : arc_.back(); }
  const std::vector<Vec3>& points() const { return points_; }

  /// The point at arc length s (clamped to [0, length]), linearly interpolated.
  Vec3 PointAt(double s) const;
  /// Unit horizontal direction of travel at s, the chord over [s - window, s + window].
  Eigen::Vector2d DirectionAt(double s, double window_m = 2.0) const;
  /// PointAt(s) moved `lateral_m` to the right of the direction of travel (left if negative).
  Vec3 OffsetPointAt(double s, double lateral_m) const;
  /// The parallel curve `lateral_m` to the right, resampled every `spacing_m` metres.
  Polyline Offset(double lateral_m, double spacing_m) const;
  /// The same curve traversed in the opposite direction.
  Polyline Reversed() const;

 private:
  size_t SegmentAt(double s) const;

  std::vector<Vec3> points_;
  std::vector<double> arc_;  ///< cumulative horizontal arc length at each point
};

/// The street centrelines and a spatial hash of their segments for distance queries.
/// Immutable after construction; safe to share between threads.
class StreetNetwork {
 public:
  struct Segment {
    Eigen::Vector2d a, b;  ///< horizontal end points
    int street = 0;
    int index = 0;  ///< the segment runs from point index to index + 1 of its street
  };

  /// centrelines[0] is the driven street; the others cross it.
  explicit StreetNetwork(std::vector<Polyline> centrelines);

  const std::vector<Polyline>& centrelines() const { return centrelines_; }
  const std::vector<Segment>& segments() const { return segments_; }

  /// Horizontal distance in metres from `xz` to the nearest centreline, capped at `max_m`;
  /// `exclude_street` >= 0 leaves that street out.
  double DistanceTo(const Eigen::Vector2d& xz, double max_m, int exclude_street = -1) const;
  /// The point of the nearest centreline nearest to `xz` (its y interpolated along the
  /// segment), searching within `max_m` first and everywhere when nothing is that near.
  Vec3 NearestPoint(const Eigen::Vector2d& xz, double max_m) const;
  /// Indices of all segments that may lie within `radius_m` of `xz` (a superset), sorted.
  std::vector<int> SegmentsNear(const Eigen::Vector2d& xz, double radius_m) const;

 private:
  std::vector<Polyline> centrelines_;
  std::vector<Segment> segments_;
  std::unordered_map<int64_t, std::vector<int>> cells_;  ///< kCellM cell -> segment ids
};

/// Horizontal distance from `p` to the segment [a, b].
double DistanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                         const Eigen::Vector2d& b);

}  // namespace semap::synth
