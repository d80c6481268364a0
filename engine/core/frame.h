#pragma once

#include <opencv2/core/mat.hpp>
#include <optional>

#include "core/pose.h"

namespace semap {

/// One time step of a stereo sequence. Images are CV_8UC1 (grayscale) or CV_8UC3 (BGR, the
/// OpenCV order). Optional parts are empty Mats / nullopt when the dataset lacks them or the
/// caller did not ask for them (see FrameParts).
struct Frame {
  int index = 0;
  double timestamp_s = 0;
  cv::Mat left;
  cv::Mat right;
  std::optional<Pose> world_from_cam;  ///< pose of the dataset's reference camera
  cv::Mat gt_labels;                   ///< CV_8UC1 class ids in the dataset's label set
  cv::Mat gt_depth;      ///< CV_32FC1 metres along the optical axis of the left camera; 0 = none
  cv::Mat gt_instances;  ///< CV_16UC1 instance ids; 0 = none
};

/// Which parts of a frame to read: reading only what is needed keeps access to long
/// sequences cheap.
struct FrameParts {
  bool left = true;
  bool right = true;
  bool ground_truth = false;  ///< labels, depth and instances where the dataset has them
};

}  // namespace semap
