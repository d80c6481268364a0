#include "groundmap/ground_plane.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>
#include <vector>

#include "core/error.h"

namespace semap {

GroundHomography::GroundHomography(const PinholeCamera& camera, const Pose& world_from_cam,
                                   const GroundPlane& plane)
    : camera_(camera), plane_(plane) {
  if (!std::isfinite(plane.height) || plane.height <= 0 ||
      std::abs(plane.normal.norm() - 1) > 1e-6) {
    throw Error("ground plane: needs a unit normal and a positive camera height");
  }
  const Mat3 rotation = world_from_cam.linear();
  const Vec3 centre = world_from_cam.translation();
  const Vec3 n = rotation * plane.normal;
  // A plane containing the vertical has no point above/below most map coordinates.
  if (std::abs(n.y()) < 0.1) throw Error("ground plane: tilted more than 84 degrees");
  const double d = plane.height + n.dot(centre);
  // World point of map coordinate (x, z): y from the plane equation n . X = d.
  Eigen::Matrix3d lift;
  lift << 1, 0, 0, -n.x() / n.y(), -n.z() / n.y(), d / n.y(), 0, 1, 0;
  lift.col(2) -= centre;
  forward_ = camera.K() * rotation.transpose() * lift;
  inverse_ = forward_.inverse();
  world_from_cam_ = world_from_cam;
}

std::optional<Vec3> GroundHomography::PixelToCamera(double u, double v) const {
  const Vec3 ray((u - camera_.cx) / camera_.fx, (v - camera_.cy) / camera_.fy, 1.0);
  const double denom = plane_.normal.dot(ray);
  if (denom <= 1e-9) return std::nullopt;  // at or above the horizon
  return ray * (plane_.height / denom);
}

std::optional<Eigen::Vector2d> GroundHomography::PixelToGround(double u, double v) const {
  const std::optional<Vec3> point = PixelToCamera(u, v);
  if (!point) return std::nullopt;
  const Vec3 world = world_from_cam_ * *point;
  return Eigen::Vector2d(world.x(), world.z());
}

std::optional<Eigen::Vector2d> GroundHomography::GroundToPixel(double x, double z) const {
  const Vec3 p = forward_ * Vec3(x, z, 1);
  if (p.z() <= 1e-9) return std::nullopt;
  return Eigen::Vector2d(p.x() / p.z(), p.y() / p.z());
}

void PlaneFitOptions::Check() const {
  if (iterations < 1) throw Error("plane fit: iterations must be >= 1");
  if (!(inlier_m > 0)) throw Error("plane fit: inlier distance must be > 0");
  if (!(min_depth_m >= 0 && max_depth_m > min_depth_m)) {
    throw Error("plane fit: needs 0 <= min depth < max depth");
  }
  if (stride < 1) throw Error("plane fit: stride must be >= 1");
  if (min_inliers < 3) throw Error("plane fit: min inliers must be >= 3");
  if (!(max_tilt_deg > 0 && max_tilt_deg < 90)) throw Error("plane fit: tilt must be in (0, 90)");
  if (!(min_height_m > 0 && max_height_m > min_height_m)) {
    throw Error("plane fit: needs 0 < min height < max height");
  }
}

namespace {

// Least-squares plane through `points`: the normal is the covariance's smallest eigenvector.
GroundPlane RefinePlane(const std::vector<Vec3>& points) {
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Mat3 cov = Mat3::Zero();
  for (const Vec3& p : points) cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Mat3> solver(cov);
  Vec3 normal = solver.eigenvectors().col(0).normalized();
  if (normal.y() < 0) normal = -normal;
  return {normal, normal.dot(mean)};
}

}  // namespace

std::optional<PlaneFit> FitGroundPlane(const cv::Mat& depth, const cv::Mat& ground_mask,
                                       const PinholeCamera& camera,
                                       const PlaneFitOptions& options) {
  options.Check();
  if (depth.type() != CV_32FC1 || ground_mask.type() != CV_8UC1 ||
      depth.size() != ground_mask.size()) {
    throw Error("plane fit: depth (CV_32FC1) and ground mask (CV_8UC1) must have one size");
  }
  std::vector<Vec3> points;
  for (int v = 0; v < depth.rows; v += options.stride) {
    const float* z_row = depth.ptr<float>(v);
    const uint8_t* m_row = ground_mask.ptr<uint8_t>(v);
    for (int u = 0; u < depth.cols; u += options.stride) {
      const double z = z_row[u];
      if (m_row[u] == 0 || !std::isfinite(z) || z < options.min_depth_m ||
          z > options.max_depth_m) {
        continue;
      }
      points.push_back(camera.Unproject(u, v, z));
    }
  }
  PlaneFit fit;
  fit.candidates = static_cast<int>(points.size());
  if (fit.candidates < options.min_inliers) return std::nullopt;

  std::mt19937_64 random(options.seed);
  std::uniform_int_distribution<std::size_t> pick(0, points.size() - 1);
  const double cos_tilt = std::cos(options.max_tilt_deg * M_PI / 180);
  GroundPlane best;
  int best_inliers = 0;
  for (int it = 0; it < options.iterations; ++it) {
    const Vec3& a = points[pick(random)];
    const Vec3& b = points[pick(random)];
    const Vec3& c = points[pick(random)];
    Vec3 normal = (b - a).cross(c - a);
    if (normal.norm() < 1e-9) continue;
    normal.normalize();
    if (normal.y() < 0) normal = -normal;
    if (normal.y() < cos_tilt) continue;
    const double height = normal.dot(a);
    int inliers = 0;
    for (const Vec3& p : points) inliers += std::abs(normal.dot(p) - height) < options.inlier_m;
    if (inliers > best_inliers) {
      best_inliers = inliers;
      best = {normal, height};
    }
  }
  if (best_inliers < options.min_inliers) return std::nullopt;
  std::vector<Vec3> inlier_points;
  inlier_points.reserve(best_inliers);
  for (const Vec3& p : points) {
    if (std::abs(best.normal.dot(p) - best.height) < options.inlier_m) inlier_points.push_back(p);
  }
  fit.plane = RefinePlane(inlier_points);
  fit.inliers = static_cast<int>(inlier_points.size());
  if (fit.plane.normal.y() < cos_tilt || fit.plane.height < options.min_height_m ||
      fit.plane.height > options.max_height_m) {
    return std::nullopt;
  }
  return fit;
}

}  // namespace semap
