#include "core/pose.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace semap {

Pose PoseFromMatrix34(const Mat34& m) {
  Eigen::JacobiSVD<Mat3> svd(m.leftCols<3>(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 r = svd.matrixU() * svd.matrixV().transpose();
  if (r.determinant() < 0) {
    Mat3 u = svd.matrixU();
    u.col(2) *= -1;
    r = u * svd.matrixV().transpose();
  }
  Pose pose = Pose::Identity();
  pose.linear() = r;
  pose.translation() = m.col(3);
  return pose;
}

bool IsValidPose(const Mat34& m, double tolerance) {
  if (!m.allFinite()) return false;
  const Mat3 r = m.leftCols<3>();
  return (r.transpose() * r - Mat3::Identity()).cwiseAbs().maxCoeff() < tolerance &&
         std::abs(r.determinant() - 1.0) < tolerance;
}

double PathLength(const std::vector<Pose>& world_from_cam) {
  double length = 0;
  for (size_t i = 1; i < world_from_cam.size(); ++i) {
    length += (world_from_cam[i].translation() - world_from_cam[i - 1].translation()).norm();
  }
  return length;
}

double RotationAngle(const Pose& pose) {
  const double c = std::clamp((pose.linear().trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c);
}

}  // namespace semap
