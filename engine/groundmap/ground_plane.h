#pragma once
// The flat-world geometry of the overhead map (METHODS section 5): a frame's ground plane in its
// camera frame, and the homography between map coordinates (world x, world z) on that plane and
// image pixels. Map coordinates are world x and z (KITTI world frames: y points down), so the
// map is the view from above with +x east and +z north.

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <optional>

#include "core/camera.h"
#include "core/pose.h"

namespace semap {

/// The plane { X : normal . X = height } in a camera's frame; `normal` is a unit vector pointing
/// from the camera towards the ground (about +y, down, for a level KITTI camera) and `height` the
/// camera's distance above the plane in metres.
struct GroundPlane {
  Vec3 normal{0, 1, 0};
  double height = 1.65;

  /// A level camera `height_m` above the ground.
  static GroundPlane Level(double height_m) { return {Vec3(0, 1, 0), height_m}; }
};

/// Pixel <-> map coordinate mapping of one frame: ground (x, z, 1) ~ inverse * (u, v, 1) and
/// pixel (u, v, 1) ~ forward * (x, z, 1), exact for the plane. Points of the plane are found by
/// moving vertically (along world y) onto it, which is why the plane must not be vertical.
class GroundHomography {
 public:
  /// Throws semap::Error when the plane is unusable (non-unit normal, height <= 0, or a plane
  /// containing the world's vertical).
  GroundHomography(const PinholeCamera& camera, const Pose& world_from_cam,
                   const GroundPlane& plane);

  const Eigen::Matrix3d& forward() const { return forward_; }
  const Eigen::Matrix3d& inverse() const { return inverse_; }

  /// The map point (world x, z) seen at pixel (u, v), or nullopt above the horizon.
  std::optional<Eigen::Vector2d> PixelToGround(double u, double v) const;
  /// The pixel showing map point (x, z), or nullopt when it lies behind the camera.
  std::optional<Eigen::Vector2d> GroundToPixel(double x, double z) const;
  /// The point of the plane at pixel (u, v) in the camera frame (nullopt above the horizon).
  std::optional<Vec3> PixelToCamera(double u, double v) const;

 private:
  PinholeCamera camera_;
  GroundPlane plane_;
  Eigen::Matrix3d forward_;
  Eigen::Matrix3d inverse_;
  Pose world_from_cam_;
};

struct PlaneFitOptions {
  int iterations = 200;       ///< RANSAC hypotheses, >= 1
  double inlier_m = 0.05;     ///< point-plane distance of an inlier, > 0
  double min_depth_m = 3;     ///< points nearer than this are not used
  double max_depth_m = 25;    ///< nor farther (stereo depth noise grows with z^2)
  int stride = 4;             ///< every stride-th pixel row and column, >= 1
  int min_inliers = 200;      ///< fewer: the fit is rejected
  double max_tilt_deg = 15;   ///< normal within this of the camera's +y, else rejected
  double min_height_m = 0.5;  ///< plausible camera heights
  double max_height_m = 4;
  std::uint64_t seed = 1;  ///< same input and seed: same plane
  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("iterations", self.iterations);
    v("inlier_m", self.inlier_m);
    v("min_depth_m", self.min_depth_m);
    v("max_depth_m", self.max_depth_m);
    v("stride", self.stride);
    v("min_inliers", self.min_inliers);
    v("max_tilt_deg", self.max_tilt_deg);
    v("min_height_m", self.min_height_m);
    v("max_height_m", self.max_height_m);
    v("seed", self.seed);
  }

  /// Throws semap::Error explaining the first unusable option.
  void Check() const;
};

struct PlaneFit {
  GroundPlane plane;
  int inliers = 0;
  int candidates = 0;  ///< points that entered the fit
};

/// RANSAC plane through the depth points (CV_32FC1 metres along the optical axis, 0/NaN = none)
/// of the pixels where `ground_mask` (CV_8UC1, non-zero = ground class, e.g. road) is set,
/// refined by least squares on the inliers. nullopt when the fit is rejected (too few points or
/// inliers, implausible tilt or height). Throws semap::Error when the sizes differ.
std::optional<PlaneFit> FitGroundPlane(const cv::Mat& depth, const cv::Mat& ground_mask,
                                       const PinholeCamera& camera,
                                       const PlaneFitOptions& options = {});

}  // namespace semap
