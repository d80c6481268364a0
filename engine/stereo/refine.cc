#include "stereo/refine.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <string>

#include "core/error.h"

namespace semap {

namespace {

// Each run of invalid pixels along a row takes the smaller disparity (the farther surface) of
// the valid pixels that bound it, or of the one that does at the image border: pixels SGBM
// rejects are mostly occluded in the right image, and occluded pixels lie on the background
// beside a foreground edge.
void FillFromBackground(cv::Mat& disparity) {
  for (int y = 0; y < disparity.rows; ++y) {
    float* d = disparity.ptr<float>(y);
    for (int x = 0; x < disparity.cols;) {
      if (d[x] >= 0) {
        ++x;
        continue;
      }
      int end = x;
      while (end < disparity.cols && d[end] < 0) ++end;
      const float left = x > 0 ? d[x - 1] : -1.0F;
      const float right = end < disparity.cols ? d[end] : -1.0F;
      const float value = left < 0 ? right : (right < 0 ? left : std::min(left, right));
      std::fill(d + x, d + end, value);
      x = end;
    }
  }
}

}  // namespace

void DisparityRefineOptions::Check() const {
  auto fail = [](const std::string& m) { throw Error("disparity refinement: " + m); };
  if (!(texture_grey > 0) || !(consistency_px > 0) || !(range_px > 0)) {
    fail("confidence scales must be > 0");
  }
  if (!(min_confidence >= 0 && min_confidence < 1)) fail("min confidence must be in [0, 1)");
  if (!(disparity_sigma_px > 0)) fail("disparity sigma must be > 0");
  if (!(confidence_floor > 0 && confidence_floor <= 1)) fail("confidence floor must be in (0, 1]");
}

RefinedDisparity RefineDisparity(const cv::Mat& left, const cv::Mat& disparity, int block_size,
                                 const DisparityRefineOptions& options) {
  options.Check();
  if (disparity.type() != CV_32FC1 || disparity.size() != left.size()) {
    throw Error("disparity refinement: a disparity map of " + std::to_string(disparity.cols) + "x" +
                std::to_string(disparity.rows) + " for an image of " + std::to_string(left.cols) +
                "x" + std::to_string(left.rows));
  }
  SEMAP_CHECK(left.type() == CV_8UC1 || left.type() == CV_8UC3);
  cv::Mat grey;
  if (left.channels() == 3) {
    cv::cvtColor(left, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = left;
  }

  // Texture: mean |dI/dx| over the matching window (central differences, grey levels/pixel).
  cv::Mat gradient;
  cv::Sobel(grey, gradient, CV_32F, 1, 0, 1, 0.5);
  gradient = cv::abs(gradient);
  cv::blur(gradient, gradient, cv::Size(block_size, block_size));
  cv::Mat median;
  cv::medianBlur(disparity, median, 5);
  // Disparity range over the 5x5 window (valid pixels): large at depth edges, where SGBM's
  // windows straddle two surfaces.
  cv::Mat high, low = disparity.clone();
  low.setTo(std::numeric_limits<float>::max(), disparity < 0);
  const cv::Mat window = cv::Mat::ones(5, 5, CV_8U);
  cv::dilate(disparity, high, window);
  cv::erode(low, low, window);

  RefinedDisparity out;
  out.disparity = disparity.clone();
  out.confidence = cv::Mat::zeros(disparity.size(), CV_32FC1);
  const auto texture_scale = static_cast<float>(1.0 / options.texture_grey);
  const auto consistency_scale = static_cast<float>(1.0 / options.consistency_px);
  const auto range_scale = static_cast<float>(1.0 / options.range_px);
  for (int y = 0; y < disparity.rows; ++y) {
    const float* g = gradient.ptr<float>(y);
    const float* m = median.ptr<float>(y);
    const float* hi = high.ptr<float>(y);
    const float* lo = low.ptr<float>(y);
    float* d = out.disparity.ptr<float>(y);
    float* c = out.confidence.ptr<float>(y);
    for (int x = 0; x < disparity.cols; ++x) {
      if (d[x] < 0) continue;
      const float t = g[x] * texture_scale;
      const float r = (d[x] - m[x]) * consistency_scale;
      const float q = (hi[x] - lo[x]) * range_scale;
      c[x] = (1.0F - std::exp(-t * t)) * std::exp(-r * r - q * q);
      if (c[x] < options.min_confidence) {
        c[x] = 0.0F;
        d[x] = -1.0F;
      }
    }
  }
  if (options.fill) FillFromBackground(out.disparity);
  return out;
}

cv::Mat DepthSigma(const cv::Mat& depth, const cv::Mat& confidence, const StereoRig& rig,
                   const DisparityRefineOptions& options) {
  SEMAP_CHECK(depth.type() == CV_32FC1 && confidence.type() == CV_32FC1 &&
              depth.size() == confidence.size());
  const double fb = rig.baseline_m * rig.left.fx;
  cv::Mat sigma(depth.size(), CV_32FC1);
  for (int y = 0; y < depth.rows; ++y) {
    const float* z = depth.ptr<float>(y);
    const float* c = confidence.ptr<float>(y);
    float* s = sigma.ptr<float>(y);
    for (int x = 0; x < depth.cols; ++x) {
      const double sigma_d =
          options.disparity_sigma_px / std::max<double>(c[x], options.confidence_floor);
      s[x] = static_cast<float>(static_cast<double>(z[x]) * z[x] * sigma_d / fb);
    }
  }
  return sigma;
}

}  // namespace semap
