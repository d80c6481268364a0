#pragma once
// Label images: index PNGs (one class id per pixel, CV_8UC1) and colour PNGs through a
// LabelSet's palette.

#include <filesystem>
#include <opencv2/core/mat.hpp>

#include "core/label_set.h"

namespace semap {

/// Ids to a BGR colour image; ids without a label get the void colour (or black).
cv::Mat ColorizeLabels(const cv::Mat& ids, const LabelSet& labels);

enum class UnknownColor { kError, kVoid };

/// BGR or RGBA-less colour image to ids. A colour not in the palette is an error naming `source`,
/// the pixel and the colour, or void when `policy` is kVoid.
cv::Mat LabelsFromColors(const cv::Mat& bgr, const LabelSet& labels, UnknownColor policy,
                         const std::filesystem::path& source);

/// Reads an index PNG and checks every id is a class or the void id of `labels`.
cv::Mat ReadLabelIndexImage(const std::filesystem::path& path, const LabelSet& labels);
/// Reads a colour-palette PNG into ids.
cv::Mat ReadLabelColorImage(const std::filesystem::path& path, const LabelSet& labels,
                            UnknownColor policy = UnknownColor::kError);
/// Reads either kind, told apart by the channel count: one channel is an index image (ids
/// checked), three or four a colour image of the set's palette (an unknown colour is an error).
cv::Mat ReadLabelImage(const std::filesystem::path& path, const LabelSet& labels);

}  // namespace semap
