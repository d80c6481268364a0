#pragma once
// Rigid transforms. Names state the frames: `world_from_cam` maps points_in_cam to points in
// world coordinates (p_world = world_from_cam * p_cam). Camera frames follow the computer-vision
// convention (x right, y down, z forward), as in KITTI.

#include <Eigen/Geometry>
#include <vector>

namespace semap {

using Pose = Eigen::Isometry3d;
using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Mat34 = Eigen::Matrix<double, 3, 4>;

/// A 3x4 [R|t] matrix as a pose; the rotation is re-orthonormalised (SVD) so that poses read
/// from text with 6-7 significant digits are exact rotations.
Pose PoseFromMatrix34(const Mat34& m);
inline Mat34 Matrix34FromPose(const Pose& pose) { return pose.matrix().topRows<3>(); }

/// True when every entry is finite and the rotation is orthonormal to `tolerance`.
bool IsValidPose(const Mat34& m, double tolerance = 1e-3);

/// Sum of distances between consecutive camera centres, in the poses' unit.
double PathLength(const std::vector<Pose>& world_from_cam);

/// Rotation angle of `pose` in radians, in [0, pi].
double RotationAngle(const Pose& pose);

}  // namespace semap
