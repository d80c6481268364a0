#pragma once
// Comparison of a rendered image with its baseline PNG for the render tests.
//
// Tolerance: a pixel differs when any channel differs by more than kChannelTolerance (24 of 255);
// an image matches when at most kMaxDifferingFraction (0.5 %) of its pixels differ. Software
// OpenGL (Mesa llvmpipe under Xvfb) renders these scenes identically run to run; the slack
// absorbs a different Mesa version moving anti-aliased line edges and shading by a level or
// two, while a missing layer, wrong colour or moved camera changes far more than 0.5 % of the
// pixels (each scene's smallest layer covers several percent of the image).

#include <filesystem>
#include <opencv2/core/mat.hpp>
#include <string>

namespace semap::render_testing {

inline constexpr int kChannelTolerance = 24;
inline constexpr double kMaxDifferingFraction = 0.005;

struct Comparison {
  bool same_size = false;
  double differing_fraction = 1;  ///< of pixels beyond kChannelTolerance
  double max_channel_difference = 255;
  cv::Mat difference;  ///< BGR: differing pixels red, others the rendered image dimmed
  bool matches() const { return same_size && differing_fraction <= kMaxDifferingFraction; }
};

Comparison CompareImages(const cv::Mat& rendered, const cv::Mat& baseline);

/// Compares `rendered` with baseline/<name>.png. With SEMAP_UPDATE_BASELINES=1 in the
/// environment it writes the baseline instead. On mismatch writes <name>_rendered.png and
/// <name>_diff.png into a folder under the system temp dir and returns a message naming them;
/// returns "" on a match.
std::string CheckAgainstBaseline(const cv::Mat& rendered, const std::string& name);

}  // namespace semap::render_testing
