#pragma once
// SLIC superpixels (Achanta et al., PAMI 2012) tuned for speed: the clustering runs on a
// downsampled 8-bit Lab image with the usual 2S x 2S window per centre, a few iterations, then
// the orphan fragments are merged into a neighbour so that every superpixel is connected. The
// label map is returned at full resolution (nearest-neighbour upsampling).

#include <opencv2/core/mat.hpp>

namespace semap {

struct SuperpixelOptions {
  int region_size_px = 24;  ///< grid step S at full resolution, >= 4
  int downsample = 2;       ///< cluster on an image this many times smaller, [1, 8]
  int iterations = 4;       ///< assignment/update rounds, [1, 20]
  float compactness = 10;   ///< m: weight of the spatial distance against Lab, > 0
  /// Throws semap::Error explaining the first unusable option.
  void Check() const;
};

struct Superpixels {
  cv::Mat labels;  ///< CV_32SC1 at the image's size, ids 0..count-1, each id one connected region
  int count = 0;
};

/// Superpixels of a BGR CV_8UC3 image. Throws semap::Error for another type or an image smaller
/// than one region.
Superpixels ComputeSuperpixels(const cv::Mat& bgr, const SuperpixelOptions& options);

}  // namespace semap
