#pragma once
// Portable Float Map: the lossless float format of Middlebury disparities, also used by Semap
// for metric depth maps. Rows are stored bottom-to-top; a negative scale means little-endian.

#include <filesystem>
#include <opencv2/core/mat.hpp>

namespace semap {

/// Reads "Pf" (CV_32FC1) or "PF" (CV_32FC3) files into top-to-bottom row order. Throws
/// semap::Error naming the file when the header is malformed or the data truncated.
cv::Mat ReadPfm(const std::filesystem::path& path);

/// Writes CV_32FC1 or CV_32FC3 as little-endian PFM, atomically.
void WritePfm(const std::filesystem::path& path, const cv::Mat& image);

}  // namespace semap
