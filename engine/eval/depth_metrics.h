#pragma once
// Accuracy of disparity and depth maps against ground truth, accumulated over frames.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "eval/histogram.h"

namespace semap {

/// Middlebury-style disparity errors over the pixels with known ground truth.
struct DisparityMetrics {
  int64_t known = 0;      ///< pixels with finite, positive ground truth
  int64_t estimated = 0;  ///< of those, pixels with a valid estimate
  double density_pct = 0;
  double bad_2_pct = 0;  ///< |error| > 2 px, invalid estimates counted as bad
  double bad_4_pct = 0;
  double bad_2_valid_pct = 0;  ///< |error| > 2 px among valid estimates only
  double bad_4_valid_pct = 0;
  /// Sub-pixel precision among valid estimates: |error| > 0.5 px and > 1 px, and the median
  /// |error| (to within 0.005 px).
  double bad_0_5_valid_pct = 0;
  double bad_1_valid_pct = 0;
  double median_abs_error_px = 0;
  double mae_px = 0;  ///< mean absolute error over valid estimates
  nlohmann::json ToJson() const;
};

class DisparityEvaluator {
 public:
  /// estimate: CV_32FC1, invalid < 0 or non-finite. truth: CV_32FC1, unknown = inf, NaN or <= 0.
  void Add(const cv::Mat& estimate, const cv::Mat& truth);
  DisparityMetrics Result() const;

 private:
  int64_t known_ = 0, estimated_ = 0, bad2_ = 0, bad4_ = 0, bad2_valid_ = 0, bad4_valid_ = 0;
  int64_t bad_half_valid_ = 0, bad1_valid_ = 0;
  double abs_error_sum_ = 0;
  Histogram abs_error_{10.0, 2000};  // 0.005 px bins up to 10 px
};

/// Depth errors of one distance band [min_m, max_m) of the ground truth.
struct DepthBandMetrics {
  double min_m = 0, max_m = 0;
  int64_t pixels = 0;  ///< ground-truth pixels in the band
  int64_t valid = 0;   ///< of those, with an estimate
  double density_pct = 0;
  double mean_abs_error_m = 0;
  double median_rel_error_pct = 0;
  double p90_rel_error_pct = 0;
  double bad_pct = 0;  ///< of the valid ones, disparity error above the evaluator's threshold
  nlohmann::json ToJson() const;
};

/// Depth error by ground-truth distance band, with relative-error quantiles. Ground truth may be
/// dense (synthetic) or sparse (LiDAR): only pixels with truth > 0 count.
class DepthEvaluator {
 public:
  /// `band_edges_m` ascending, e.g. {0, 10, 20, 40, 80}; the last band is open-ended when the
  /// final edge is infinity. `baseline_focal` = B f turns depth errors into disparity errors for
  /// the bad-pixel rate (> `bad_threshold_px`); 0 disables it.
  DepthEvaluator(std::vector<double> band_edges_m, double baseline_focal,
                 double bad_threshold_px = 2.0);
  void Add(const cv::Mat& estimate_m, const cv::Mat& truth_m);
  std::vector<DepthBandMetrics> Bands() const;
  DepthBandMetrics Overall() const;

 private:
  struct Band {
    int64_t pixels = 0, valid = 0, bad = 0;
    double abs_error_sum = 0;
    Histogram relative{1.0, 2000};  // 0.05 % bins up to 100 %
  };
  DepthBandMetrics Summarise(const Band& band, double min_m, double max_m) const;

  std::vector<double> edges_;
  double baseline_focal_;
  double bad_threshold_px_;
  std::vector<Band> bands_;
};

}  // namespace semap
