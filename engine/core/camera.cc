#include "core/camera.h"

#include <cmath>
#include <sstream>

#include "core/error.h"

namespace semap {

Mat3 PinholeCamera::K() const {
  Mat3 k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

void PinholeCamera::Check(const std::string& source) const {
  const bool finite =
      std::isfinite(fx) && std::isfinite(fy) && std::isfinite(cx) && std::isfinite(cy);
  if (!finite || fx <= 0 || fy <= 0) {
    std::ostringstream s;
    s << "invalid intrinsics (fx=" << fx << ", fy=" << fy << ", cx=" << cx << ", cy=" << cy
      << "): focal lengths must be positive and finite";
    throw Error(source, s.str());
  }
  if (width <= 0 || height <= 0) {
    throw Error(source,
                "invalid image size " + std::to_string(width) + "x" + std::to_string(height));
  }
}

Pose StereoRig::left_from_right() const {
  Pose pose = Pose::Identity();
  pose.translation() = Vec3(baseline_m, 0, 0);
  return pose;
}

StereoRig StereoRig::FromKittiProjections(const Mat34& p_left, const Mat34& p_right, int width,
                                          int height, const std::string& source) {
  StereoRig rig;
  rig.left.fx = p_left(0, 0);
  rig.left.fy = p_left(1, 1);
  rig.left.cx = p_left(0, 2);
  rig.left.cy = p_left(1, 2);
  rig.left.width = width;
  rig.left.height = height;
  rig.left.Check(source);
  const double tolerance = 1e-6 * std::max(1.0, rig.left.fx);
  if ((p_left.leftCols<3>() - p_right.leftCols<3>()).cwiseAbs().maxCoeff() > tolerance) {
    throw Error(source,
                "left and right projection matrices have different intrinsics; "
                "the images are not a rectified stereo pair");
  }
  rig.baseline_m = -(p_right(0, 3) - p_left(0, 3)) / rig.left.fx;
  if (!(rig.baseline_m > 0)) {
    std::ostringstream s;
    s << "stereo baseline " << rig.baseline_m
      << " m is not positive: the right camera must lie to the right of the left one";
    throw Error(source, s.str());
  }
  // P = K [I | t]: t = K^-1 P(:,3) is the reference origin in the left camera frame.
  const Vec3 t = rig.left.K().inverse() * p_left.col(3);
  rig.reference_from_left = Pose::Identity();
  rig.reference_from_left.translation() = -t;
  return rig;
}

}  // namespace semap
