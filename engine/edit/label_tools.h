#pragma once
// The pixel sets of the hand-labelling tools, on an image of `size` (x right, y down; the
// centre of pixel (u, v) is the point (u, v)). Every set is exact and documented here, so that
// a test can hand-compute it and the GUI and scripts agree to the pixel:
//  - brush: the pixels whose centre lies within `radius` of the segment from `from` to `to`
//    (a round dab when they coincide): |c - segment| <= radius;
//  - polygon: the pixels whose centre is inside the polygon by the even-odd rule on scanlines,
//    with the top-left convention: an edge counts on the rows y with y_min <= y < y_max, and on
//    each row the pixels with x_left <= x < x_right between crossings are inside. So the
//    rectangle (0,0) (100,0) (100,50) (0,50) is exactly the 100 x 50 pixels x < 100, y < 50, and
//    two polygons sharing an edge never both take a pixel;
//  - flood: the 4-connected region of the pixels whose label equals the seed's;
//  - superpixel: the pixels of the superpixels under the given points.
// Sets are row-major offsets (y * width + x), ascending, without repeats.

#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>
#include <vector>

namespace semap {

using PixelSet = std::vector<std::int32_t>;

PixelSet BrushPixels(cv::Size size, cv::Point2d from, cv::Point2d to, double radius);
/// A brush stroke through `points` (one dab when there is one point).
PixelSet StrokePixels(cv::Size size, const std::vector<cv::Point2d>& points, double radius);
/// Fewer than three vertices: empty.
PixelSet PolygonPixels(cv::Size size, const std::vector<cv::Point2d>& vertices);
/// `labels` CV_8UC1 (or CV_16UC1); a seed outside the image gives an empty set.
PixelSet FloodPixels(const cv::Mat& labels, cv::Point seed);
/// `superpixels` CV_32SC1 ids; every superpixel under one of `points` (rounded to the nearest
/// pixel; points outside the image are ignored).
PixelSet SuperpixelPixels(const cv::Mat& superpixels, const std::vector<cv::Point2d>& points);

/// Which pixels an edit may change (the brush's "protect other classes").
struct Protection {
  enum class Mode { kNone, kVoidOnly, kOnlyClass } mode = Mode::kNone;
  int label = 0;  ///< kOnlyClass: the class that may be painted over
};
/// The pixels of `pixels` that `protection` lets an edit of `labels` change; `void_id` is the
/// label set's void.
PixelSet Protect(const PixelSet& pixels, const cv::Mat& labels, const Protection& protection,
                 int void_id);

/// The pixels of `pixels` (as a mask) inside the image, for drawing and tests.
cv::Mat PixelMask(cv::Size size, const PixelSet& pixels);

}  // namespace semap
