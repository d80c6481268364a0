#pragma once
// Dense per-pixel features of the multi-feature TextonBoost kind (METHODS.md section 2):
//  - a 17-filter bank (Winn et al. 2005) on CIE Lab: Gaussians sigma 1, 2, 4 on L, a, b (9);
//    Laplacians of Gaussian sigma 1, 2, 4, 8 on L (4); x and y derivatives of Gaussian sigma
//    2, 4 on L (4); responses whitened and quantised to textons by nearest k-means centre;
//    optionally after a per-image photometric normalisation (exposure and white balance);
//  - gradient orientation: per cell, the mean gradient magnitude in each of a few unsigned
//    orientation bins (a HOG cell histogram, from the sigma-2 derivative responses);
//  - pixel location (x / width, y / height);
//  - with depth: depth, height above the road plane and verticality of the surface normal.
// The classifier reads two kinds of channel (see FeatureStack): "point" channels at the pixel
// itself and "context" channels averaged over rectangles offset from it, through integral
// images on a grid of cell_px x cell_px cells.

#include <algorithm>
#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "core/camera.h"

namespace semap {

inline constexpr int kNumFilters = 17;
/// Point channels: the 17 filter responses (not whitened), x / width, y / height, then the three
/// depth cues when present.
inline constexpr int kPointLocationX = kNumFilters;
inline constexpr int kPointLocationY = kNumFilters + 1;
inline constexpr int kNumPointChannelsNoDepth = kNumFilters + 2;
inline constexpr int kNumDepthCues = 3;

/// Stereo or ground-truth depth of a frame, for the 3D cues.
struct DepthCues {
  cv::Mat depth_m;  ///< CV_32FC1 metres along the optical axis, same size as the image; 0 = none
  PinholeCamera camera;
  /// Camera centre above the road plane, metres; the plane is taken level with the camera (a
  /// vehicle-mounted camera looking along the road), so height = camera_height_m - y_cam.
  double camera_height_m = 1.65;
};

/// How an image's features are computed; a model records the options it was trained with.
struct PixelFeatureOptions {
  int cell_px = 4;  ///< side of the context grid's cells, pixels
  /// Before the filter bank, L is scaled so that its 97th percentile is 100 and a, b are shifted
  /// to a zero image mean (grey world): a drive at dusk then looks like one at noon. Off by
  /// default: it helps CamVid's dusk drive but costs the synthetic street 8.8 points
  /// (docs/results.md, "CamVid by drive").
  bool normalise = false;
  /// Gradient-orientation context channels (0 = none, at most 16).
  int orientation_bins = 6;
};

/// Depth cue channels (CV_32FC3): depth clipped to [0, 80] m, height above the road clipped to
/// [-5, 20] m, |n_y| of the surface normal (1 = horizontal surface); all 0 where depth is
/// unknown. Throws semap::Error when the depth map does not match `image_size`.
cv::Mat ComputeDepthCues(const DepthCues& cues, cv::Size image_size);

/// The 17 filter responses of a BGR (CV_8UC3) or grey (CV_8UC1) image: CV_32FC(17), in the
/// order of the header comment; `normalise` as PixelFeatureOptions::normalise.
cv::Mat ComputeFilterResponses(const cv::Mat& image, bool normalise);

/// k-means texton dictionary over whitened filter responses.
class TextonDictionary {
 public:
  TextonDictionary() = default;
  /// Clusters `samples` (N x 17 CV_32F rows of raw responses) into `k` textons. Deterministic
  /// for a given `seed`.
  static TextonDictionary Learn(const cv::Mat& samples, int k, uint32_t seed);
  TextonDictionary(std::vector<float> mean, std::vector<float> inv_std, std::vector<float> centres);

  int size() const { return static_cast<int>(centres_.size() / kNumFilters); }
  /// Texton index (CV_8UC1; k <= 256) of every pixel of `responses` (from
  /// ComputeFilterResponses): nearest centre in whitened space.
  cv::Mat Assign(const cv::Mat& responses) const;

  const std::vector<float>& mean() const { return mean_; }
  const std::vector<float>& inv_std() const { return inv_std_; }
  const std::vector<float>& centres() const { return centres_; }  ///< k x 17, row-major

 private:
  std::vector<float> mean_, inv_std_, centres_;
};

/// Integral images of the context channels over the cell grid: plane c holds
/// sum over cells [0, x) x [0, y) of the channel's per-cell mean, (grid_h + 1) x (grid_w + 1).
struct ContextIntegrals {
  int cell_px = 4;
  int grid_w = 0, grid_h = 0, channels = 0;
  std::vector<float> sums;

  const float* plane(int c) const {
    return sums.data() + static_cast<std::size_t>(c) * (grid_w + 1) * (grid_h + 1);
  }
  /// Mean of channel c over cells [x0, x1) x [y0, y1), clamped to the grid; 0 when empty.
  float RectMean(int c, int x0, int y0, int x1, int y1) const {
    x0 = std::clamp(x0, 0, grid_w);
    x1 = std::clamp(x1, 0, grid_w);
    y0 = std::clamp(y0, 0, grid_h);
    y1 = std::clamp(y1, 0, grid_h);
    if (x1 <= x0 || y1 <= y0) return 0.0F;
    const float* s = plane(c);
    const int stride = grid_w + 1;
    const float sum =
        s[y1 * stride + x1] - s[y0 * stride + x1] - s[y1 * stride + x0] + s[y0 * stride + x0];
    return sum / static_cast<float>((x1 - x0) * (y1 - y0));
  }
};

/// Context channels: one per texton (fraction of the cell's pixels with that texton), then
/// L, a, b, then the orientation bins, then the depth cues when present.
inline int NumContextChannels(int num_textons, const PixelFeatureOptions& options, bool depth) {
  return num_textons + 3 + options.orientation_bins + (depth ? kNumDepthCues : 0);
}

/// All features of one image.
struct FeatureStack {
  int width = 0, height = 0;
  int point_channels = 0;
  /// Point channels are kept for pixels whose x and y are multiples of point_stride only.
  int point_stride = 1;
  int point_w = 0;  ///< (width - 1) / point_stride + 1
  /// Pixel-major: point[((y / s) * point_w + x / s) * point_channels + c].
  std::vector<float> point;
  ContextIntegrals context;

  /// x and y must be multiples of point_stride.
  const float* PointAt(int x, int y) const {
    return point.data() +
           (static_cast<std::size_t>(y / point_stride) * point_w + x / point_stride) *
               point_channels;
  }
};

/// Computes the features of a BGR/grey image; `depth` (may be null) adds the depth cues.
/// Point channels are stored on the grid of every point_stride-th pixel (what a classifier on
/// that grid reads); the context channels always use every pixel.
FeatureStack ComputeFeatures(const cv::Mat& image, const TextonDictionary& textons,
                             const PixelFeatureOptions& options, const DepthCues* depth,
                             int point_stride = 1);

}  // namespace semap
