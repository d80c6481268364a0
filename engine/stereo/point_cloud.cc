#include "stereo/point_cloud.h"

#include <cmath>
#include <opencv2/core.hpp>

#include "core/error.h"

namespace semap {

PointCloud DepthToPointCloud(const cv::Mat& depth, const cv::Mat& image,
                             const PinholeCamera& camera, const Pose& world_from_cam, int stride) {
  SEMAP_CHECK(depth.type() == CV_32FC1 && stride >= 1);
  SEMAP_CHECK(image.empty() || image.size() == depth.size());
  const Eigen::Matrix3f rotation = world_from_cam.linear().cast<float>();
  const Eigen::Vector3f translation = world_from_cam.translation().cast<float>();
  PointCloud cloud;
  for (int v = 0; v < depth.rows; v += stride) {
    const float* z = depth.ptr<float>(v);
    for (int u = 0; u < depth.cols; u += stride) {
      if (!(z[u] > 0)) continue;
      const Eigen::Vector3f p = camera.Unproject(u, v, z[u]).cast<float>();
      cloud.points.push_back(rotation * p + translation);
      if (image.empty()) continue;
      if (image.channels() == 1) {
        const uint8_t g = image.at<uint8_t>(v, u);
        cloud.colors.push_back({g, g, g});
      } else {
        const cv::Vec3b bgr = image.at<cv::Vec3b>(v, u);
        cloud.colors.push_back({bgr[2], bgr[1], bgr[0]});
      }
    }
  }
  return cloud;
}

cv::Mat DepthFromScan(const std::vector<Eigen::Vector4f>& scan, const Pose& cam_from_velo,
                      const PinholeCamera& camera) {
  cv::Mat depth(camera.height, camera.width, CV_32FC1, cv::Scalar(0));
  const Eigen::Matrix3d rotation = cam_from_velo.linear();
  const Vec3 translation = cam_from_velo.translation();
  for (const Eigen::Vector4f& point : scan) {
    const Vec3 p = rotation * point.head<3>().cast<double>() + translation;
    if (p.z() <= 0.1) continue;
    const Vec2 pixel = camera.Project(p);
    const int u = static_cast<int>(std::lround(pixel.x()));
    const int v = static_cast<int>(std::lround(pixel.y()));
    if (u < 0 || v < 0 || u >= camera.width || v >= camera.height) continue;
    float& z = depth.at<float>(v, u);
    if (z == 0 || p.z() < z) z = static_cast<float>(p.z());
  }
  return depth;
}

}  // namespace semap
