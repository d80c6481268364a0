#pragma once
// Unsupervised over-segmentations of an image, for the CRFs, the recursive labeller and the
// labelling tools:
//  - SLIC superpixels (Achanta et al., PAMI 2012) tuned for speed: the clustering runs on a
//    downsampled 8-bit Lab image with the usual 2S x 2S window per centre, a few iterations,
//    then the orphan fragments are merged into a neighbour so that every superpixel is
//    connected. The label map is returned at full resolution (nearest-neighbour upsampling).
//  - mean-shift segments: mean-shift filtering, then regions of similar filtered colour (the
//    image CRF's Robust P^N cliques).

#include <opencv2/core/mat.hpp>
#include <opencv2/core/matx.hpp>

namespace semap {

struct SuperpixelOptions {
  int region_size_px = 24;  ///< grid step S at full resolution, >= 4
  int downsample = 2;       ///< cluster on an image this many times smaller, [1, 8]
  int iterations = 4;       ///< assignment/update rounds, [1, 20]
  float compactness = 10;   ///< m: weight of the spatial distance against Lab, > 0
  /// Throws semap::Error explaining the first unusable option.
  void Check() const;
  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("region_size_px", self.region_size_px);
    v("downsample", self.downsample);
    v("iterations", self.iterations);
    v("compactness", self.compactness);
  }
};

struct Superpixels {
  cv::Mat labels;  ///< CV_32SC1 at the image's size, ids 0..count-1, each id one connected region
  int count = 0;
};

/// Superpixels of a BGR CV_8UC3 image. Throws semap::Error for another type or an image smaller
/// than one region.
Superpixels ComputeSuperpixels(const cv::Mat& bgr, const SuperpixelOptions& options);

/// One unsupervised segmentation: mean-shift filtering, then regions of similar filtered colour.
struct MeanShiftParams {
  double spatial_radius = 8.0;  ///< pixels
  double colour_radius = 12.0;  ///< in 8-bit colour units
  int min_segment_pixels = 40;  ///< smaller regions join their most similar neighbour
  /// Segments on the image resized by this factor (radii and sizes scaled with it), ids
  /// upsampled by nearest neighbour: 0.5 is several times faster, boundaries within ~2 px.
  double scale = 0.5;
  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("spatial_radius", self.spatial_radius);
    v("colour_radius", self.colour_radius);
    v("min_segment_pixels", self.min_segment_pixels);
    v("scale", self.scale);
  }
};

/// Segment ids (CV_32SC1, 0..count-1) of a mean-shift segmentation of a BGR image.
cv::Mat MeanShiftSegments(const cv::Mat& bgr, const MeanShiftParams& params, int* count = nullptr);

/// Squared distance of two BGR colours in 8-bit units.
inline int ColourDistanceSquared(const cv::Vec3b& a, const cv::Vec3b& b) {
  const int d0 = a[0] - b[0];
  const int d1 = a[1] - b[1];
  const int d2 = a[2] - b[2];
  return d0 * d0 + d1 * d1 + d2 * d2;
}

}  // namespace semap
