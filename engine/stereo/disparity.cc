#include "stereo/disparity.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "core/error.h"

namespace semap {

void StereoOptions::Check() const {
  auto fail = [](const std::string& m) { throw Error("stereo options: " + m); };
  if (num_disparities <= 0 || num_disparities % 16 != 0) {
    fail("num_disparities must be a positive multiple of 16, got " +
         std::to_string(num_disparities));
  }
  if (block_size < 1 || block_size > 11 || block_size % 2 == 0) {
    fail("block_size must be odd and in 1..11, got " + std::to_string(block_size));
  }
  if (p1 < 0 || p2 < 0 || (p2 != 0 && p2 <= p1)) fail("need 0 <= p1 < p2 (or both 0)");
  if (uniqueness_ratio < 0 || uniqueness_ratio > 100) fail("uniqueness_ratio must be in 0..100");
  if (speckle_window < 0 || speckle_range < 0) fail("speckle settings must be non-negative");
  if (!(min_depth_m > 0) || !(max_depth_m > min_depth_m)) {
    fail("need 0 < min_depth_m < max_depth_m");
  }
  refine.Check();
}

namespace {

// OpenCV writes the disparity as 16 d + q, q = trunc((16 (C- - C+) + D) / (2 D)) with
// D = C- + C+ - 2 C0: the parabola's offset p = (C- - C+) / (2 D), rounded, except that the
// truncation towards zero puts 16 p in (q - 1.5, q - 0.5] for q < 0. Per value of q (the low
// four bits) the table holds e - q / 16, e = 2 p / (1 + 2 |p|) the equiangular offset, with p
// the middle of its interval (for q = 8 and -7 the end of p's range, +-1/2, 0.008 px from the
// middle of what is left of it); for q = 0 (16 p in (-1.5, 0.5)) p = 0, so that symmetric
// costs stay where they are (-1 / 32 and -1 / 64 measured the same on Middlebury and the
// development street, docs/results.md).
const std::array<float, 16>& EquiangularCorrection() {
  static const std::array<float, 16> table = [] {
    std::array<float, 16> t{};
    for (int bits = 0; bits < 16; ++bits) {
      const int q = bits <= 8 ? bits : bits - 16;  // OpenCV's q is in [-7, 8]
      const double p = (q >= 0 ? q : q - 1) / 16.0;
      const double e = 2 * p / (1 + 2 * std::abs(p));
      t[bits] = static_cast<float>(e - q / 16.0);
    }
    return t;
  }();
  return table;
}

}  // namespace

cv::Mat ComputeSgbm(const cv::Mat& left, const cv::Mat& right, const StereoOptions& options) {
  SEMAP_CHECK(left.size() == right.size() && left.type() == right.type())
      << "left " << left.cols << "x" << left.rows << " right " << right.cols << "x" << right.rows;
  SEMAP_CHECK(left.type() == CV_8UC1 || left.type() == CV_8UC3);
  const int channels = left.channels();
  const int area = options.block_size * options.block_size;
  const int p1 = options.p1 > 0 ? options.p1 : 8 * channels * area;
  const int p2 = options.p2 > 0 ? options.p2 : 32 * channels * area;
  int mode = cv::StereoSGBM::MODE_SGBM_3WAY;
  if (options.mode == StereoOptions::Mode::kSgbm) mode = cv::StereoSGBM::MODE_SGBM;
  if (options.mode == StereoOptions::Mode::kHh) mode = cv::StereoSGBM::MODE_HH;
  const auto sgbm = cv::StereoSGBM::create(options.min_disparity, options.num_disparities,
                                           options.block_size, p1, p2, options.left_right_max_diff,
                                           options.pre_filter_cap, options.uniqueness_ratio,
                                           options.speckle_window, options.speckle_range, mode);
  cv::Mat fixed;  // CV_16S, 1/16 pixel; invalid = (min_disparity - 1) * 16
  if (options.pad_left_border) {
    const int pad = std::max(0, options.min_disparity + options.num_disparities);
    cv::Mat left_padded, right_padded;
    cv::copyMakeBorder(left, left_padded, 0, 0, pad, 0, cv::BORDER_REPLICATE);
    cv::copyMakeBorder(right, right_padded, 0, 0, pad, 0, cv::BORDER_REPLICATE);
    sgbm->compute(left_padded, right_padded, fixed);
    fixed = fixed.colRange(pad, fixed.cols);
  } else {
    sgbm->compute(left, right, fixed);
  }
  cv::Mat disparity;
  fixed.convertTo(disparity, CV_32F, 1.0 / 16.0);
  if (options.subpixel == StereoOptions::Subpixel::kEquiangular) {
    const auto& correction = EquiangularCorrection();
    for (int r = 0; r < fixed.rows; ++r) {
      const int16_t* in = fixed.ptr<int16_t>(r);
      float* out = disparity.ptr<float>(r);
      for (int c = 0; c < fixed.cols; ++c) out[c] += correction[in[c] & 15];
    }
  }
  const float invalid = static_cast<float>(options.min_disparity) - 0.5f;
  disparity.setTo(-1.0f, disparity <= invalid);
  return disparity;
}

RefinedDisparity ComputeStereo(const cv::Mat& left, const cv::Mat& right,
                               const StereoOptions& options) {
  return RefineDisparity(left, ComputeSgbm(left, right, options), options.block_size,
                         options.refine);
}

cv::Mat DepthFromDisparity(const cv::Mat& disparity, const StereoRig& rig,
                           const StereoOptions& options) {
  SEMAP_CHECK(disparity.type() == CV_32FC1);
  const float bf = static_cast<float>(rig.baseline_m * rig.left.fx);
  const float min_depth = static_cast<float>(options.min_depth_m);
  const float max_depth = static_cast<float>(options.max_depth_m);
  cv::Mat depth(disparity.size(), CV_32FC1);
  for (int r = 0; r < disparity.rows; ++r) {
    const float* d = disparity.ptr<float>(r);
    float* z = depth.ptr<float>(r);
    for (int c = 0; c < disparity.cols; ++c) {
      const float value = d[c] > 0 ? bf / d[c] : 0.0f;
      z[c] = value >= min_depth && value <= max_depth ? value : 0.0f;
    }
  }
  return depth;
}

}  // namespace semap
