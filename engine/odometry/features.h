#pragma once
// Stereo features for visual odometry: bucketed FAST corners refined to sub-pixel, upright ORB
// descriptors, and a sub-pixel right-image match for each by 1-D block matching along the row.

#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <vector>

namespace semap {

struct FeatureOptions {
  int fast_threshold = 12;          ///< FAST intensity threshold (grey levels)
  int bucket_size_px = 48;          ///< side of the square buckets of the detection grid
  int per_bucket = 5;               ///< strongest corners kept per bucket
  int max_disparity_px = 160;       ///< stereo search range
  int stereo_window = 5;            ///< half size of the SAD window (pixels) of the stereo match
  double stereo_uniqueness = 0.85;  ///< best SAD must be below this share of the second best
  double min_disparity_px = 2.0;    ///< matches nearer infinity are left without depth
  void Check() const;
  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("fast_threshold", self.fast_threshold);
    v("bucket_size_px", self.bucket_size_px);
    v("per_bucket", self.per_bucket);
    v("max_disparity_px", self.max_disparity_px);
    v("stereo_window", self.stereo_window);
    v("stereo_uniqueness", self.stereo_uniqueness);
    v("min_disparity_px", self.min_disparity_px);
  }
};

/// One left-image feature of a frame, with its stereo match when one was found.
struct StereoFeature {
  float u = 0, v = 0;  ///< left pixel, sub-pixel
  float u_right = -1;  ///< right pixel column (same row), < 0 when unmatched
  float response = 0;
  int landmark = -1;  ///< landmark id assigned by the odometry, -1 = none
  bool has_depth() const { return u_right >= 0; }
  float disparity() const { return u - u_right; }
};

struct StereoFeatures {
  std::vector<StereoFeature> features;
  cv::Mat descriptors;  ///< CV_8U, 32 bytes (ORB) per row, one row per feature
};

/// Detects and matches features of a rectified grayscale stereo pair (CV_8UC1). Thread-safe.
StereoFeatures DetectStereoFeatures(const cv::Mat& left, const cv::Mat& right,
                                    const FeatureOptions& options);

/// Normalised cross-correlation of two (2r+1)^2 patches centred at sub-pixel positions
/// (bilinear); -1 when a patch leaves the image.
double PatchNcc(const cv::Mat& a, float ua, float va, const cv::Mat& b, float ub, float vb, int r);

}  // namespace semap
