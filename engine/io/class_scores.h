#pragma once
// Per-pixel class probabilities of one image: what a unary classifier (Semap's own or any
// external network) hands to the CRFs and 3D stages. On disk as a NumPy array (.npy, or .npz
// holding one array named "scores") of shape (height, width, num_labels), dtype uint8
// (probability * 255, rounded) or float32; see docs/file-formats.md.

#include <cstdint>
#include <filesystem>
#include <opencv2/core/mat.hpp>
#include <span>
#include <string>
#include <vector>

namespace semap {

struct ClassScores {
  int width = 0;
  int height = 0;
  int num_labels = 0;
  /// Pixel-major probabilities: p[(y * width + x) * num_labels + l]; each pixel sums to ~1.
  std::vector<float> p;

  ClassScores() = default;
  ClassScores(int w, int h, int labels)
      : width(w),
        height(h),
        num_labels(labels),
        p(static_cast<std::size_t>(w) * h * labels, 0.0F) {}

  std::span<float> pixel(int x, int y) {
    return {p.data() + (static_cast<std::size_t>(y) * width + x) * num_labels,
            static_cast<std::size_t>(num_labels)};
  }
  std::span<const float> pixel(int x, int y) const {
    return {p.data() + (static_cast<std::size_t>(y) * width + x) * num_labels,
            static_cast<std::size_t>(num_labels)};
  }
};

enum class ScoresEncoding { kUint8, kFloat32 };

/// Writes `scores` atomically; the extension (.npy or .npz) picks the container.
void WriteClassScores(const std::filesystem::path& path, const ClassScores& scores,
                      ScoresEncoding encoding = ScoresEncoding::kUint8);

/// Reads a .npy/.npz scores file (uint8 or float32, C order). Throws semap::Error naming the
/// file for a missing, truncated or malformed file, a wrong shape, or (when expected_labels > 0)
/// a label count other than expected_labels.
ClassScores ReadClassScores(const std::filesystem::path& path, int expected_labels = -1);

/// The most probable label of each pixel (CV_8UC1; ties go to the lower label).
cv::Mat ArgmaxLabels(const ClassScores& scores);

}  // namespace semap
