#pragma once
// Beyond the raw SGBM disparity: a confidence per pixel, filling of the pixels SGBM rejects from
// their background side, and the depth uncertainty that follows from both.
//
//   confidence c = texture(g) * consistency(r) * flatness(q) at pixels SGBM accepted (its
//   left-right and uniqueness checks), 0 elsewhere, with
//     texture(g)     = 1 - exp(-(g / texture_grey)^2), g the mean |dI/dx| over the matching
//                      window (flat regions match anything),
//     consistency(r) = exp(-(r / consistency_px)^2), r the distance of d from the median of its
//                      5x5 neighbourhood (isolated outliers),
//     flatness(q)    = exp(-(q / range_px)^2), q the disparity range over the 5x5 neighbourhood
//                      (depth edges, where the matching window straddles two surfaces and
//                      the foreground bleeds into the background).
//   Chosen on a development street (synthetic seed 7), docs/results.md, "Depth refinement".
//   Pixels below min_confidence become invalid. Filling (optional) gives each run of invalid
//   pixels along a row the smaller disparity of the valid pixels bounding it (the background:
//   SGBM rejects mostly pixels occluded in the right image). Filled pixels keep confidence 0
//   (the fill is marked). Measured against an edge-aware fill (ximgproc's fast global smoother
//   of c d over c, guided by the left image), which mixes the two sides of every occlusion:
//   docs/results.md, "Depth refinement".
//   sigma_d = disparity_sigma_px / max(c, confidence_floor);  sigma_z = z^2 sigma_d / (f B).

#include <opencv2/core/mat.hpp>

#include "core/camera.h"

namespace semap {

struct DisparityRefineOptions {
  double texture_grey = 0.5;        ///< grey levels per pixel at which texture confidence is 63 %
  double consistency_px = 1.0;      ///< median deviation at which consistency is 37 %
  double range_px = 2.0;            ///< 5x5 disparity range at which flatness is 37 %
  float min_confidence = 0.0F;      ///< pixels below become invalid (0 keeps what SGBM kept)
  bool fill = false;                ///< fill invalid pixels from the background side
  double disparity_sigma_px = 0.3;  ///< disparity noise at confidence 1
  double confidence_floor = 0.05;   ///< sigma_d at most disparity_sigma_px / this (fill too)

  /// Throws semap::Error explaining the first unusable option.
  void Check() const;
  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("texture_grey", self.texture_grey);
    v("consistency_px", self.consistency_px);
    v("range_px", self.range_px);
    v("min_confidence", self.min_confidence);
    v("fill", self.fill);
    v("disparity_sigma_px", self.disparity_sigma_px);
    v("confidence_floor", self.confidence_floor);
  }
};

/// A disparity map (CV_32FC1 pixels, negative = invalid) and its confidence (CV_32FC1 in
/// [0, 1], 0 where invalid or filled).
struct RefinedDisparity {
  cv::Mat disparity;
  cv::Mat confidence;
};

/// Confidence, thresholding and filling of an SGBM disparity of `left` (CV_8UC1 or CV_8UC3).
RefinedDisparity RefineDisparity(const cv::Mat& left, const cv::Mat& disparity, int block_size,
                                 const DisparityRefineOptions& options);

/// Depth standard deviation (CV_32FC1 metres, 0 where depth is 0) of a depth map from disparity
/// with the given confidence.
cv::Mat DepthSigma(const cv::Mat& depth, const cv::Mat& confidence, const StereoRig& rig,
                   const DisparityRefineOptions& options);

}  // namespace semap
