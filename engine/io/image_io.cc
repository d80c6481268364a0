#include "io/image_io.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstring>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "io/atomic_file.h"

namespace semap {
namespace {

constexpr std::array<unsigned char, 8> kPngSignature = {0x89, 'P',  'N',  'G',
                                                        '\r', '\n', 0x1a, '\n'};

uint32_t ReadBigEndian32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3];
}

bool IsPng(const std::string& bytes) {
  return bytes.size() >= 8 && std::memcmp(bytes.data(), kPngSignature.data(), 8) == 0;
}

// libpng (through OpenCV) decodes a PNG cut after its image data as a partly grey image
// without failing, so check the chunk structure up to IEND ourselves.
void CheckPngComplete(const std::filesystem::path& path, const std::string& bytes) {
  size_t pos = 8;
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  while (pos + 12 <= bytes.size()) {
    const uint32_t length = ReadBigEndian32(data + pos);
    if (std::memcmp(data + pos + 4, "IEND", 4) == 0) return;
    pos += 12 + static_cast<size_t>(length);
  }
  throw Error(path, "truncated PNG (file ends before its IEND chunk)");
}

// The size a PNG's IHDR claims, checked against kMaxImageSide before anything is decoded.
cv::Size PngSize(const std::filesystem::path& path, const unsigned char* header, size_t bytes) {
  if (bytes < 24) throw Error(path, "truncated PNG (file ends inside its header)");
  if (std::memcmp(header + 12, "IHDR", 4) != 0)
    throw Error(path, "PNG without an IHDR header chunk");
  const uint32_t width = ReadBigEndian32(header + 16), height = ReadBigEndian32(header + 20);
  if (width == 0 || height == 0 || width > kMaxImageSide || height > kMaxImageSide) {
    throw Error(path, "PNG header claims " + std::to_string(width) + "x" + std::to_string(height) +
                          " pixels; Semap reads images of 1 to " + std::to_string(kMaxImageSide) +
                          " pixels a side");
  }
  return {static_cast<int>(width), static_cast<int>(height)};
}

}  // namespace

cv::Mat ReadImage(const std::filesystem::path& path, ImageMode mode) {
  const std::string bytes = ReadFileBytes(path);
  if (bytes.empty()) throw Error(path, "empty file, expected an image");
  if (IsPng(bytes)) {
    PngSize(path, reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size());
    CheckPngComplete(path, bytes);
  }
  int flags = cv::IMREAD_UNCHANGED;
  if (mode == ImageMode::kGray) flags = cv::IMREAD_GRAYSCALE;
  if (mode == ImageMode::kColor) flags = cv::IMREAD_COLOR;
  const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
  cv::Mat image;
  try {
    image = cv::imdecode(buffer, flags);
  } catch (const cv::Exception& e) {  // e.g. a JPEG header past OpenCV's pixel limit
    throw Error(path, std::string("cannot decode image: ") + e.err);
  }
  if (image.empty()) throw Error(path, "cannot decode image (truncated or not an image file)");
  if (image.cols > static_cast<int>(kMaxImageSide) ||
      image.rows > static_cast<int>(kMaxImageSide)) {
    throw Error(path, std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                          " pixels; Semap reads images up to " + std::to_string(kMaxImageSide) +
                          " pixels a side");
  }
  return image;
}

cv::Size ReadImageSize(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw Error(path, std::filesystem::exists(path) ? "cannot open image" : "file not found");
  std::array<unsigned char, 24> header{};
  in.read(reinterpret_cast<char*>(header.data()), header.size());
  if (in.gcount() >= 8 && std::memcmp(header.data(), kPngSignature.data(), 8) == 0) {
    return PngSize(path, header.data(), static_cast<size_t>(in.gcount()));
  }
  return ReadImage(path).size();
}

void WriteImage(const std::filesystem::path& path, const cv::Mat& image, int png_compression) {
  if (image.empty()) throw Error(path, "refusing to write an empty image");
  AtomicFile file(path);
  const std::vector<int> params = {cv::IMWRITE_PNG_COMPRESSION, png_compression};
  bool ok = false;
  try {
    ok = cv::imwrite(file.temp_path().string(), image, params);
  } catch (const cv::Exception& e) {
    throw Error(path, std::string("cannot write image: ") + e.what());
  }
  if (!ok) throw Error(path, "cannot write image (unsupported format or folder not writable)");
  file.Commit();
}

bool IsImageFile(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".ppm" || ext == ".pgm" ||
         ext == ".bmp";
}

std::vector<std::filesystem::path> ListImageFiles(const std::filesystem::path& dir) {
  if (!std::filesystem::is_directory(dir)) throw Error(dir, "is not a folder");
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    // Hidden files are left out: a write cut short leaves its temporary ".name.tmp-*.png".
    if (entry.is_regular_file() && IsImageFile(entry.path()) &&
        !entry.path().filename().string().starts_with(".")) {
      files.push_back(entry.path());
    }
  }
  if (files.empty()) {
    throw Error(dir, "empty folder: no images (.png, .jpg, .jpeg, .ppm, .pgm or .bmp)");
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::map<std::string, std::filesystem::path> FilesByStem(
    const std::filesystem::path& dir, const std::vector<std::string>& extensions) {
  if (!std::filesystem::is_directory(dir)) throw Error(dir, "is not a folder");
  std::map<std::string, std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::filesystem::path& p = entry.path();
    if (!entry.is_regular_file() || p.filename().string().starts_with(".") ||
        std::find(extensions.begin(), extensions.end(), p.extension().string()) ==
            extensions.end()) {
      continue;
    }
    const auto [it, inserted] = files.emplace(p.stem().string(), p);
    if (!inserted) {
      throw Error(p, "has the same file stem as " + it->second.filename().string() +
                         "; frames are paired by stem, so keep one");
    }
  }
  if (files.empty()) {
    std::string list;
    for (const std::string& e : extensions) list += (list.empty() ? "" : ", ") + e;
    throw Error(dir, "holds no " + list + " files");
  }
  return files;
}

}  // namespace semap
