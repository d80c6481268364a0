#include "synth/drive.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.h"
#include "synth/random.h"

namespace semap::synth {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kPathSampleM = 0.5;

/// A piece of constant curvature (positive turns right) of a generated course.
struct Piece {
  double s0 = 0, length = 0, curvature = 0;
  Eigen::Vector2d p0{0, 0};
  double heading0 = 0;

  double HeadingAt(double s) const { return heading0 + curvature * (s - s0); }
  Eigen::Vector2d PointAt(double s) const {
    const double ds = s - s0;
    if (std::abs(curvature) < 1e-12) {
      return p0 + ds * Eigen::Vector2d(std::sin(heading0), std::cos(heading0));
    }
    const double h1 = HeadingAt(s);
    return p0 +
           Eigen::Vector2d(std::cos(heading0) - std::cos(h1), std::sin(h1) - std::sin(heading0)) /
               curvature;
  }
};

class Course {
 public:
  explicit Course(double start_s) { end_.s0 = start_s; }
  void Add(double length, double curvature) {
    Piece piece;
    piece.s0 = pieces_.empty() ? end_.s0 : pieces_.back().s0 + pieces_.back().length;
    piece.p0 = pieces_.empty() ? Eigen::Vector2d(0, piece.s0) : pieces_.back().PointAt(piece.s0);
    piece.heading0 = pieces_.empty() ? 0.0 : pieces_.back().HeadingAt(piece.s0);
    piece.length = length;
    piece.curvature = curvature;
    pieces_.push_back(piece);
  }
  double end_s() const { return pieces_.back().s0 + pieces_.back().length; }
  double end_heading() const { return pieces_.back().HeadingAt(end_s()); }
  const Piece& At(double s) const {
    for (const Piece& piece : pieces_) {
      if (s < piece.s0 + piece.length) return piece;
    }
    return pieces_.back();
  }

 private:
  Piece end_;
  std::vector<Piece> pieces_;
};

/// The road centre `lateral_m` to the right of the path at s, and a crossing road through it.
Polyline CrossingCentreline(const Polyline& camera_path, double s, double lateral_m,
                            double angle_rad, double half_length_m) {
  const Vec3 centre = camera_path.OffsetPointAt(s, lateral_m);
  const Eigen::Vector2d dir = camera_path.DirectionAt(s, 10.0);
  const Eigen::Vector2d across =
      Eigen::Rotation2Dd(angle_rad) * RightOf(dir);  // perpendicular, slightly skewed
  std::vector<Vec3> points;
  for (double t = -half_length_m; t <= half_length_m + 1e-9; t += 2.0) {
    points.emplace_back(centre.x() + t * across.x(), centre.y(), centre.z() + t * across.y());
  }
  return Polyline(points);
}

void AddStreets(const DriveLayout& layout, const std::vector<double>& junction_s, Rng& rng,
                Drive* drive) {
  const double lateral = -0.5 * layout.lane_width_m;
  drive->street_centrelines.push_back(drive->camera_path.Offset(lateral, 1.0));
  for (const double s : junction_s) {
    drive->street_centrelines.push_back(CrossingCentreline(drive->camera_path, s, lateral,
                                                           rng.Uniform(-12, 12) * kDeg,
                                                           layout.crossing_half_length_m));
  }
}

/// A level camera at `xz`, height y, heading (0 = along +z, positive turns towards +x).
Pose CameraPoseAt(const Eigen::Vector2d& xz, double y, double heading_rad) {
  return LevelPose(xz, y, Eigen::Vector2d(std::sin(heading_rad), std::cos(heading_rad)));
}

}  // namespace

Drive GenerateDrive(int frames, double frame_spacing_m, uint64_t seed, const DriveLayout& layout) {
  SEMAP_CHECK(frames >= 1 && frame_spacing_m >= 0);
  Rng rng(HashCombine(seed, 0xD121E));
  const double last_s = (frames - 1) * frame_spacing_m;
  const double end_s = last_s + layout.lookahead_m;
  Course course(-layout.lookbehind_m);
  std::vector<double> junction_s;
  const double first_straight = rng.Uniform(60, 80);
  course.Add(layout.lookbehind_m + first_straight, 0);
  junction_s.push_back(rng.Uniform(28, 40));
  double next_junction = junction_s.back() + layout.junction_spacing_m * rng.Uniform(0.7, 1.3);
  while (course.end_s() < end_s) {
    // Turn back towards the initial heading when the course has turned far, so that long
    // generated drives meander instead of circling.
    const double heading = course.end_heading();
    double side = rng.Bernoulli(0.5) ? 1.0 : -1.0;
    if (std::abs(heading) > 45 * kDeg && rng.Bernoulli(0.8)) side = heading > 0 ? -1.0 : 1.0;
    const double radius = rng.Uniform(30, 90);
    const double angle = rng.Uniform(25, 80) * kDeg;
    course.Add(radius * angle, side / radius);
    const double straight = rng.Uniform(40, 140);
    const double straight_start = course.end_s();
    course.Add(straight, 0);
    const double middle = straight_start + 0.5 * straight;
    if (straight >= 50 && middle >= next_junction) {
      junction_s.push_back(middle + rng.Uniform(-10, 10));
      next_junction = junction_s.back() + layout.junction_spacing_m * rng.Uniform(0.7, 1.3);
    }
  }

  Drive drive;
  std::vector<Vec3> centres;
  for (double s = -layout.lookbehind_m; s <= end_s + 1e-9; s += kPathSampleM) {
    const Eigen::Vector2d p = course.At(s).PointAt(s);
    centres.emplace_back(p.x(), 0.0, p.y());
  }
  drive.camera_path = Polyline(centres);
  drive.first_frame_s = layout.lookbehind_m;
  drive.last_frame_s = layout.lookbehind_m + last_s;
  for (int i = 0; i < frames; ++i) {
    const double s = i * frame_spacing_m;
    const Piece& piece = course.At(s);
    drive.world_from_cam.push_back(CameraPoseAt(piece.PointAt(s), 0.0, piece.HeadingAt(s)));
  }
  drive.world_from_cam.front() = Pose::Identity();        // exact, not merely to rounding
  for (double& s : junction_s) s += layout.lookbehind_m;  // to camera_path arc length
  AddStreets(layout, junction_s, rng, &drive);
  return drive;
}

Drive DriveAlongPoses(const std::vector<Pose>& world_from_cam, int frames, uint64_t seed,
                      const DriveLayout& layout) {
  SEMAP_CHECK(frames >= 1 && frames <= static_cast<int>(world_from_cam.size()));
  Rng rng(HashCombine(seed, 0xD121E));
  Drive drive;
  drive.world_from_cam.assign(world_from_cam.begin(), world_from_cam.begin() + frames);

  const auto forward_of = [](const Pose& pose) {
    const Vec3 z = pose.linear().col(2);
    const Eigen::Vector2d f(z.x(), z.z());
    return f.norm() > 1e-6 ? Eigen::Vector2d(f.normalized()) : Eigen::Vector2d(0, 1);
  };
  std::vector<Vec3> centres;
  const Vec3 first = world_from_cam.front().translation();
  const Eigen::Vector2d back = -forward_of(world_from_cam.front());
  for (double t = layout.lookbehind_m; t > 0; t -= 1.0) {
    centres.emplace_back(first.x() + t * back.x(), first.y(), first.z() + t * back.y());
  }
  // Arc length along the kept centres, to know where the frames and the look-ahead end.
  double travelled = 0;
  double last_frame_travelled = 0;
  for (size_t i = 0; i < world_from_cam.size(); ++i) {
    const Vec3 c = world_from_cam[i].translation();
    if (!centres.empty()) {
      const double step = (Horizontal(c) - Horizontal(centres.back())).norm();
      if (step < 0.3 && i + 1 != static_cast<size_t>(frames)) continue;  // standing still
      travelled += step;
    }
    centres.push_back(c);
    if (i + 1 == static_cast<size_t>(frames)) last_frame_travelled = travelled;
    if (i >= static_cast<size_t>(frames) && travelled > last_frame_travelled + layout.lookahead_m) {
      break;
    }
  }
  if (travelled < last_frame_travelled + layout.lookahead_m) {  // the poses end: go straight on
    const Vec3 last = centres.back();
    const Eigen::Vector2d ahead = forward_of(world_from_cam.back());
    for (double t = 1.0; t <= layout.lookahead_m; t += 1.0) {
      centres.emplace_back(last.x() + t * ahead.x(), last.y(), last.z() + t * ahead.y());
    }
  }
  drive.camera_path = Polyline(centres);
  drive.first_frame_s = layout.lookbehind_m;
  drive.last_frame_s = layout.lookbehind_m + last_frame_travelled;

  // Junctions where the course runs straight (heading change below 6 degrees over 50 m).
  std::vector<double> junction_s;
  double next = drive.first_frame_s + rng.Uniform(25, 45);
  const Polyline& path = drive.camera_path;
  for (double s = next; s < path.length() - 30; s += 5.0) {
    if (s < next) continue;
    const double turn = std::acos(
        std::clamp(path.DirectionAt(s - 25, 5).dot(path.DirectionAt(s + 25, 5)), -1.0, 1.0));
    if (turn < 6 * kDeg) {
      junction_s.push_back(s);
      next = s + layout.junction_spacing_m * rng.Uniform(0.7, 1.3);
    }
  }
  AddStreets(layout, junction_s, rng, &drive);
  return drive;
}

}  // namespace semap::synth
