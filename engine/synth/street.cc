#include "synth/street.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace semap::synth {
namespace {

constexpr double kCellM = 16.0;

int64_t CellKey(int64_t i, int64_t j) { return (i << 32) ^ (j & 0xFFFFFFFF); }

}  // namespace

Pose LevelPose(const Eigen::Vector2d& xz, double y, const Eigen::Vector2d& forward) {
  const Eigen::Vector2d f = forward.normalized();
  Pose pose = Pose::Identity();
  // Columns: x = y cross z (to the right), y down, z forward.
  pose.linear() << f.y(), 0, f.x(), 0, 1, 0, -f.x(), 0, f.y();
  pose.translation() = Vec3(xz.x(), y, xz.y());
  return pose;
}

Polyline::Polyline(const std::vector<Vec3>& points_in_world) {
  for (const Vec3& p : points_in_world) {
    if (!points_.empty() && (Horizontal(p) - Horizontal(points_.back())).norm() < 1e-3) continue;
    const double step = points_.empty() ? 0.0 : (Horizontal(p) - Horizontal(points_.back())).norm();
    arc_.push_back(arc_.empty() ? 0.0 : arc_.back() + step);
    points_.push_back(p);
  }
  SEMAP_CHECK(points_.size() >= 2) << "a polyline needs two distinct points";
}

size_t Polyline::SegmentAt(double s) const {
  const auto it = std::upper_bound(arc_.begin(), arc_.end(), s);
  const size_t i = it == arc_.begin() ? 0 : static_cast<size_t>(it - arc_.begin()) - 1;
  return std::min(i, points_.size() - 2);
}

Vec3 Polyline::PointAt(double s) const {
  s = std::clamp(s, 0.0, length());
  const size_t i = SegmentAt(s);
  const double t = (s - arc_[i]) / (arc_[i + 1] - arc_[i]);
  return points_[i] + t * (points_[i + 1] - points_[i]);
}

Eigen::Vector2d Polyline::DirectionAt(double s, double window_m) const {
  double s0 = std::max(0.0, s - window_m), s1 = std::min(length(), s + window_m);
  if (s1 - s0 < 1e-6) {
    s0 = std::max(0.0, s1 - 1e-3);
    s1 = std::min(length(), s0 + 1e-3);
  }
  Eigen::Vector2d d = Horizontal(PointAt(s1)) - Horizontal(PointAt(s0));
  if (d.norm() < 1e-9) {  // a hairpin inside the window: fall back to the local segment
    const size_t i = SegmentAt(std::clamp(s, 0.0, length()));
    d = Horizontal(points_[i + 1]) - Horizontal(points_[i]);
  }
  return d.normalized();
}

Vec3 Polyline::OffsetPointAt(double s, double lateral_m) const {
  const Eigen::Vector2d right = RightOf(DirectionAt(s));
  return PointAt(s) + lateral_m * Vec3(right.x(), 0, right.y());
}

Polyline Polyline::Offset(double lateral_m, double spacing_m) const {
  SEMAP_CHECK(spacing_m > 0);
  const int n = std::max(1, static_cast<int>(std::ceil(length() / spacing_m)));
  std::vector<Vec3> points;
  points.reserve(n + 1);
  for (int i = 0; i <= n; ++i) points.push_back(OffsetPointAt(length() * i / n, lateral_m));
  return Polyline(points);
}

Polyline Polyline::Reversed() const {
  return Polyline(std::vector<Vec3>(points_.rbegin(), points_.rend()));
}

double DistanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                         const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

StreetNetwork::StreetNetwork(std::vector<Polyline> centrelines)
    : centrelines_(std::move(centrelines)) {
  SEMAP_CHECK(!centrelines_.empty());
  for (int street = 0; street < static_cast<int>(centrelines_.size()); ++street) {
    const auto& points = centrelines_[street].points();
    for (size_t i = 0; i + 1 < points.size(); ++i) {
      const Segment segment{Horizontal(points[i]), Horizontal(points[i + 1]), street,
                            static_cast<int>(i)};
      const int id = static_cast<int>(segments_.size());
      segments_.push_back(segment);
      const Eigen::Vector2d lo = segment.a.cwiseMin(segment.b) / kCellM;
      const Eigen::Vector2d hi = segment.a.cwiseMax(segment.b) / kCellM;
      for (int64_t ci = std::floor(lo.x()); ci <= std::floor(hi.x()); ++ci) {
        for (int64_t cj = std::floor(lo.y()); cj <= std::floor(hi.y()); ++cj) {
          cells_[CellKey(ci, cj)].push_back(id);
        }
      }
    }
  }
}

std::vector<int> StreetNetwork::SegmentsNear(const Eigen::Vector2d& xz, double radius_m) const {
  std::vector<int> ids;
  const int64_t i0 = std::floor((xz.x() - radius_m) / kCellM);
  const int64_t i1 = std::floor((xz.x() + radius_m) / kCellM);
  const int64_t j0 = std::floor((xz.y() - radius_m) / kCellM);
  const int64_t j1 = std::floor((xz.y() + radius_m) / kCellM);
  for (int64_t i = i0; i <= i1; ++i) {
    for (int64_t j = j0; j <= j1; ++j) {
      const auto it = cells_.find(CellKey(i, j));
      if (it != cells_.end()) ids.insert(ids.end(), it->second.begin(), it->second.end());
    }
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

Vec3 StreetNetwork::NearestPoint(const Eigen::Vector2d& xz, double max_m) const {
  std::vector<int> ids = SegmentsNear(xz, max_m);
  if (ids.empty()) {
    ids.resize(segments_.size());
    for (size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<int>(i);
  }
  double best = std::numeric_limits<double>::max();
  Vec3 nearest = Vec3::Zero();
  for (const int id : ids) {
    const Segment& segment = segments_[id];
    const Eigen::Vector2d ab = segment.b - segment.a;
    const double t = std::clamp((xz - segment.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    const double d = (xz - (segment.a + t * ab)).squaredNorm();
    if (d < best) {
      best = d;
      const auto& points = centrelines_[segment.street].points();
      nearest = points[segment.index] + t * (points[segment.index + 1] - points[segment.index]);
    }
  }
  return nearest;
}

double StreetNetwork::DistanceTo(const Eigen::Vector2d& xz, double max_m,
                                 int exclude_street) const {
  double best = max_m;
  for (const int id : SegmentsNear(xz, max_m)) {
    const Segment& segment = segments_[id];
    if (segment.street == exclude_street) continue;
    best = std::min(best, DistanceToSegment(xz, segment.a, segment.b));
  }
  return best;
}

}  // namespace semap::synth
