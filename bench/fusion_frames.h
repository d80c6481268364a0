#pragma once
// Depth maps shared by the fusion benchmarks (Semap and Open3D side by side): ground-truth
// depth and colour of a synthetic street, depth beyond kBenchMaxDepthM set to 0 (no depth).

#include <opencv2/core/mat.hpp>
#include <vector>

#include "core/camera.h"
#include "core/pose.h"

namespace semap::bench {

inline constexpr double kBenchMaxDepthM = 20;
inline constexpr double kBenchTruncationVoxels = 6;  // the same truncation for every library

struct FusionFrames {
  PinholeCamera camera;
  std::vector<cv::Mat> depth;  ///< CV_32FC1 metres
  std::vector<cv::Mat> color;  ///< CV_8UC3 BGR
  std::vector<Pose> world_from_cam;
};

const FusionFrames& BenchFrames();

}  // namespace semap::bench
