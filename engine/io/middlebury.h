#pragma once
// Middlebury 2014 stereo calibration (calib.txt). Disparities are in disp0.pfm (io/pfm.h).

#include <filesystem>

#include "core/pose.h"

namespace semap {

struct MiddleburyCalib {
  Mat3 cam0 = Mat3::Identity();  ///< left intrinsics
  Mat3 cam1 = Mat3::Identity();  ///< right intrinsics
  double doffs = 0;              ///< x difference of principal points, pixels
  double baseline_mm = 0;
  int width = 0, height = 0;
  int ndisp = 0;  ///< conservative bound on the number of disparity levels

  /// Z = baseline * f / (d + doffs), in millimetres.
  double DepthMmFromDisparity(double disparity_px) const {
    return baseline_mm * cam0(0, 0) / (disparity_px + doffs);
  }
};

/// Image sides a calibration may give, pixels (the largest Middlebury images are about 3000).
inline constexpr double kMaxMiddleburySide = 100000;

/// Throws semap::Error naming the file for a missing key, a malformed matrix or bad values:
/// width and height whole in 1..kMaxMiddleburySide, ndisp whole in 0..width, finite matrices,
/// principal points inside the image, positive focal length and baseline.
MiddleburyCalib ReadMiddleburyCalib(const std::filesystem::path& path);

}  // namespace semap
