#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "core/camera.h"
#include "core/mesh.h"

namespace semap {

/// Back-projects every valid (non-zero) depth pixel of every `stride`-th row and column into
/// points in the frame given by `world_from_cam` (identity: the camera frame), coloured from
/// `image` (CV_8UC1 or CV_8UC3 BGR; may be empty).
PointCloud DepthToPointCloud(const cv::Mat& depth, const cv::Mat& image,
                             const PinholeCamera& camera, const Pose& world_from_cam,
                             int stride = 1);

/// A sparse depth image (CV_32FC1 metres, 0 = no return) of a LiDAR scan seen by `camera`:
/// points are moved by cam_from_velo, those in front of the camera are projected to the
/// nearest pixel and the nearest return per pixel is kept.
cv::Mat DepthFromScan(const std::vector<Eigen::Vector4f>& scan, const Pose& cam_from_velo,
                      const PinholeCamera& camera);

}  // namespace semap
