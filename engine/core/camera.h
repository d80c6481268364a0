#pragma once
// Pinhole intrinsics and the rectified stereo rig.

#include <string>

#include "core/pose.h"

namespace semap {

/// Pinhole camera of a rectified image. Pixel centres are at integer coordinates
/// (the OpenCV / KITTI convention): pixel (u, v) = (fx x/z + cx, fy y/z + cy).
struct PinholeCamera {
  double fx = 0, fy = 0;  ///< focal lengths in pixels
  double cx = 0, cy = 0;  ///< principal point in pixels
  int width = 0, height = 0;

  Mat3 K() const;
  /// Projects a point in this camera's frame (z > 0 expected) to pixel coordinates.
  Vec2 Project(const Vec3& point_in_cam) const {
    return {fx * point_in_cam.x() / point_in_cam.z() + cx,
            fy * point_in_cam.y() / point_in_cam.z() + cy};
  }
  /// The point at depth z (along the optical axis) seen at pixel (u, v).
  Vec3 Unproject(double u, double v, double z) const {
    return {(u - cx) / fx * z, (v - cy) / fy * z, z};
  }
  bool Contains(const Vec2& pixel) const {
    return pixel.x() > -0.5 && pixel.y() > -0.5 && pixel.x() < width - 0.5 &&
           pixel.y() < height - 0.5;
  }
  /// Throws semap::Error naming `source` when the intrinsics are unusable.
  void Check(const std::string& source) const;
};

/// A rectified stereo pair: both cameras share intrinsics and orientation, the right camera
/// sits `baseline_m` along the left camera's +x axis.
struct StereoRig {
  PinholeCamera left;
  double baseline_m = 0;
  /// Pose of the left camera in the frame that dataset poses refer to (KITTI: cam0). Identity
  /// for grayscale KITTI (cam0/cam1); for colour KITTI (cam2/cam3) a small x offset.
  Pose reference_from_left = Pose::Identity();

  /// Depth in metres of disparity d pixels: z = B f / d.
  double DepthFromDisparity(double disparity_px) const {
    return baseline_m * left.fx / disparity_px;
  }
  double DisparityFromDepth(double depth_m) const { return baseline_m * left.fx / depth_m; }
  Pose left_from_right() const;

  /// From two rectified KITTI projection matrices P = K [I | t] of the left and right camera
  /// (P0/P1 or P2/P3). The baseline is -(P_right(0,3) - P_left(0,3)) / fx; the left camera's
  /// offset from cam0 is -P_left(0..2,3) scaled by K^-1. Throws semap::Error naming `source`
  /// when the matrices are not a rectified pair.
  static StereoRig FromKittiProjections(const Mat34& p_left, const Mat34& p_right, int width,
                                        int height, const std::string& source);
};

}  // namespace semap
