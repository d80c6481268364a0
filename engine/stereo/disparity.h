#pragma once
// Disparity by semi-global block matching (Hirschmueller 2008, OpenCV StereoSGBM) and metric
// depth z = B f / d.

#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>
#include <string>

#include "core/camera.h"
#include "io/json_fields.h"
#include "stereo/refine.h"

namespace semap {

struct StereoOptions {
  enum class Mode {
    kSgbm,      ///< 5 scan-line directions, single-threaded in OpenCV
    kSgbm3Way,  ///< 3 directions, parallel, fastest
    kHh,        ///< full 8 directions, most accurate, much more memory
  };
  /// How SGBM's 1/16-pixel disparity is read. OpenCV fits a parabola through the costs at the
  /// best disparity and its two neighbours; with matching costs that grow linearly away from
  /// the minimum (absolute differences) that pulls estimates towards integers ("pixel
  /// locking", 0.10 px at a quarter pixel). The equiangular fit (a V through the same three
  /// costs; Shimizu and Okutomi 2001) is a function of the parabola's offset p alone,
  /// e = 2p / (1 + 2|p|), so it is recovered from OpenCV's output exactly, up to its rounding.
  enum class Subpixel { kParabola, kEquiangular };
  int min_disparity = 0;      ///< pixels
  int num_disparities = 128;  ///< search range in pixels, a positive multiple of 16
  int block_size = 5;         ///< matching window side, odd, 1..11 pixels
  /// Smoothness penalties for disparity changes of 1 and of more than 1 pixel; 0 picks
  /// 8*C*block^2 and 32*C*block^2 (C = image channels), OpenCV's recommendation.
  int p1 = 0, p2 = 0;
  int uniqueness_ratio = 10;  ///< percent margin of the best cost over the second best
  int speckle_window = 100;   ///< largest blob (pixels) removed as a speckle; 0 disables
  int speckle_range = 2;      ///< disparity variation within a connected blob, pixels
  int pre_filter_cap = 63;    ///< clip of the x-derivative prefilter
  /// Left-right consistency: largest allowed difference (pixels) between the left disparity and
  /// the right disparity it points to; negative disables the check.
  int left_right_max_diff = 1;
  Mode mode = Mode::kSgbm3Way;
  Subpixel subpixel = Subpixel::kEquiangular;
  /// SGBM leaves the leftmost min_disparity + num_disparities columns unmatched; padding both
  /// images on the left by that much (replicated border) lets those columns match whatever part
  /// of their range lies inside the right image. The consistency checks reject the rest.
  bool pad_left_border = true;
  double min_depth_m = 1.0;  ///< depths outside [min, max] are invalid
  double max_depth_m = 80.0;
  /// Confidence, thresholding and filling after SGBM (stereo/refine.h).
  DisparityRefineOptions refine;

  static constexpr json::Names kModeNames{std::to_array<json::Named<Mode>>(
      {{Mode::kSgbm, "sgbm"}, {Mode::kSgbm3Way, "sgbm3way"}, {Mode::kHh, "hh"}})};
  static constexpr json::Names kSubpixelNames{std::to_array<json::Named<Subpixel>>(
      {{Subpixel::kParabola, "parabola"}, {Subpixel::kEquiangular, "equiangular"}})};

  /// Throws semap::Error explaining the first invalid option.
  void Check() const;
  nlohmann::json ToJson() const { return json::Write(*this); }
  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("min_disparity", self.min_disparity);
    v("num_disparities", self.num_disparities);
    v("block_size", self.block_size);
    v("p1", self.p1);
    v("p2", self.p2);
    v("uniqueness_ratio", self.uniqueness_ratio);
    v("speckle_window", self.speckle_window);
    v("speckle_range", self.speckle_range);
    v("pre_filter_cap", self.pre_filter_cap);
    v("left_right_max_diff", self.left_right_max_diff);
    v("mode", self.mode, kModeNames);
    v("subpixel", self.subpixel, kSubpixelNames);
    v("pad_left_border", self.pad_left_border);
    v("min_depth_m", self.min_depth_m);
    v("max_depth_m", self.max_depth_m);
    v("refine", self.refine);
  }
};

/// OpenCV's SGBM alone (with options.subpixel): sub-pixel disparity of the left image, CV_32FC1 in
/// pixels; invalid pixels are negative. `left` and `right` are rectified CV_8UC1 or CV_8UC3 images
/// of the same size. Thread-safe.
cv::Mat ComputeSgbm(const cv::Mat& left, const cv::Mat& right, const StereoOptions& options);

/// The stereo stage: ComputeSgbm, then confidence, thresholding and filling (options.refine).
RefinedDisparity ComputeStereo(const cv::Mat& left, const cv::Mat& right,
                               const StereoOptions& options);

/// Metric depth (CV_32FC1, metres along the optical axis, 0 = invalid) from a disparity map:
/// z = B f / d, with d <= 0 and depths outside the options' range invalid.
cv::Mat DepthFromDisparity(const cv::Mat& disparity, const StereoRig& rig,
                           const StereoOptions& options);

}  // namespace semap
