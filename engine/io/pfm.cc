#include "io/pfm.h"

#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <sstream>

#include "core/error.h"
#include "io/atomic_file.h"

namespace semap {

cv::Mat ReadPfm(const std::filesystem::path& path) {
  const std::string bytes = ReadFileBytes(path);
  std::istringstream header(bytes);
  std::string magic;
  int width = 0, height = 0;
  double scale = 0;
  header >> magic >> width >> height >> scale;
  if (!header || (magic != "Pf" && magic != "PF")) {
    throw Error(path, "not a PFM file (expected a 'Pf' or 'PF' header with width, height, scale)");
  }
  if (width <= 0 || height <= 0 || width > 1 << 16 || height > 1 << 16 || scale == 0 ||
      !std::isfinite(scale)) {
    throw Error(path, "malformed PFM header (size " + std::to_string(width) + "x" +
                          std::to_string(height) + ", scale " + std::to_string(scale) + ")");
  }
  // The single whitespace character after the scale; a file ending there has no pixels.
  const int separator = header.get();
  if (separator == std::char_traits<char>::eof() || !std::isspace(separator)) {
    throw Error(path, "truncated PFM: the file ends in its header, before the pixels");
  }
  const int channels = magic == "PF" ? 3 : 1;
  const auto position = header.tellg();
  if (position < 0) throw Error(path, "truncated PFM: the file ends in its header");
  const auto offset = static_cast<size_t>(position);
  const size_t row_bytes = sizeof(float) * channels * width;
  const size_t expected = row_bytes * height;
  if (bytes.size() < offset + expected) {
    throw Error(path, "truncated PFM: expected " + std::to_string(expected) +
                          " bytes of pixels, found " + std::to_string(bytes.size() - offset));
  }
  const bool file_little = scale < 0;
  const bool host_little = std::endian::native == std::endian::little;
  cv::Mat image(height, width, channels == 3 ? CV_32FC3 : CV_32FC1);
  for (int r = 0; r < height; ++r) {
    // PFM stores the bottom row first.
    const char* src = bytes.data() + offset + row_bytes * (height - 1 - r);
    auto* dst = image.ptr<unsigned char>(r);
    std::memcpy(dst, src, row_bytes);
    if (file_little != host_little) {
      for (size_t i = 0; i < row_bytes; i += 4) {
        std::swap(dst[i], dst[i + 3]);
        std::swap(dst[i + 1], dst[i + 2]);
      }
    }
  }
  return image;
}

void WritePfm(const std::filesystem::path& path, const cv::Mat& image) {
  if (image.type() != CV_32FC1 && image.type() != CV_32FC3) {
    throw Error(path, "PFM holds CV_32FC1 or CV_32FC3 images only");
  }
  static_assert(std::endian::native == std::endian::little, "PFM writer assumes little endian");
  WriteFileAtomically(path, [&](std::ostream& out) {
    out << (image.channels() == 3 ? "PF" : "Pf") << "\n"
        << image.cols << " " << image.rows << "\n-1\n";
    const size_t row_bytes = image.elemSize() * image.cols;
    for (int r = image.rows - 1; r >= 0; --r) {
      out.write(image.ptr<char>(r), static_cast<std::streamsize>(row_bytes));
    }
  });
}

}  // namespace semap
