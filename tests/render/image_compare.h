#pragma once
// Comparison of a rendered image with its baseline PNG for the render tests.
//
// Tolerance: a pixel differs when any channel differs by more than kChannelTolerance (24 of 255);
// an image matches when at most kMaxDifferingFraction (0.2 %) of its pixels differ and the
// mean difference over all channels is at most kMaxMeanDifference (2 levels). Software OpenGL
// (Mesa llvmpipe under Xvfb, Debian 12's Mesa) renders these scenes identically run to run:
// measured 0 differing pixels. The smallest layers cover 0.34 % (the trajectory of
// mesh_height_overview), 0.36 % (the highlighted frustum of map_top_down) and 0.50 % (the
// frustums of mesh_label_chase) of their images, so losing any of them fails (hiding the
// trajectory: 0.42 % differ), and so does a shift of every pixel by 3 levels or more. The slack
// is for another CPU's llvmpipe code moving anti-aliased edges and shading by a level or two.

#include <filesystem>
#include <opencv2/core/mat.hpp>
#include <string>

namespace semap::render_testing {

inline constexpr int kChannelTolerance = 24;
inline constexpr double kMaxDifferingFraction = 0.002;
inline constexpr double kMaxMeanDifference = 2.0;

struct Comparison {
  bool same_size = false;
  double differing_fraction = 1;  ///< of pixels beyond kChannelTolerance
  double max_channel_difference = 255;
  double mean_difference = 255;  ///< over every channel of every pixel, levels
  cv::Mat difference;            ///< BGR: differing pixels red, others the rendered image dimmed
  bool matches() const {
    return same_size && differing_fraction <= kMaxDifferingFraction &&
           mean_difference <= kMaxMeanDifference;
  }
};

Comparison CompareImages(const cv::Mat& rendered, const cv::Mat& baseline);

/// Compares `rendered` with baseline/<name>.png. With SEMAP_UPDATE_BASELINES=1 in the
/// environment it writes the baseline instead. On mismatch writes <name>_rendered.png and
/// <name>_diff.png into a folder under the system temp dir and returns a message naming them;
/// returns "" on a match.
std::string CheckAgainstBaseline(const cv::Mat& rendered, const std::string& name);

}  // namespace semap::render_testing
