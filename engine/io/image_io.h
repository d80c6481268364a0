#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

namespace semap {

enum class ImageMode {
  kUnchanged,  ///< as stored (8/16-bit, 1/3/4 channels)
  kGray,       ///< CV_8UC1
  kColor,      ///< CV_8UC3, BGR
};

/// The largest image side Semap reads (a PNG header claiming more is refused before decoding).
inline constexpr uint32_t kMaxImageSide = 16384;

/// Reads a PNG/JPEG/PPM image. Throws semap::Error naming the file when it is missing, empty,
/// truncated or not an image.
cv::Mat ReadImage(const std::filesystem::path& path, ImageMode mode = ImageMode::kUnchanged);

/// Image size without decoding the pixels (PNG header); throws semap::Error like ReadImage.
cv::Size ReadImageSize(const std::filesystem::path& path);

/// Writes an image atomically; the format follows the extension (PNG: lossless, 8 or 16 bit).
/// `png_compression` 0..9 trades speed for size.
void WriteImage(const std::filesystem::path& path, const cv::Mat& image, int png_compression = 3);

/// True for the image files Semap reads: .png, .jpg, .jpeg, .ppm, .pgm, .bmp (any case).
bool IsImageFile(const std::filesystem::path& path);

/// Image files directly in `dir`, sorted by name, hidden ones (e.g. an interrupted write's
/// temporary file) left out; no image is opened. Throws semap::Error naming `dir` when it is
/// missing or holds no images.
std::vector<std::filesystem::path> ListImageFiles(const std::filesystem::path& dir);

/// The files directly in `dir` whose extension is one of `extensions` (".png", lower case), by
/// file stem, for pairing folders frame by frame; hidden files (e.g. partial outputs) are
/// skipped. Throws semap::Error naming `dir` when it is not a folder or holds none, or two files
/// share a stem.
std::map<std::string, std::filesystem::path> FilesByStem(
    const std::filesystem::path& dir, const std::vector<std::string>& extensions);

}  // namespace semap
