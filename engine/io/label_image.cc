#include "io/label_image.h"

#include <opencv2/core.hpp>
#include <sstream>

#include "core/error.h"
#include "io/image_io.h"

namespace semap {

cv::Mat ColorizeLabels(const cv::Mat& ids, const LabelSet& labels) {
  SEMAP_CHECK(ids.type() == CV_8UC1) << "label images are CV_8UC1";
  std::array<cv::Vec3b, 256> lut{};
  for (int id = 0; id < 256; ++id) {
    Rgb c = labels.has_void() ? labels.at(labels.void_id()).color : Rgb{0, 0, 0};
    if (labels.IsClass(id)) c = labels.at(id).color;
    lut[id] = cv::Vec3b(c[2], c[1], c[0]);
  }
  cv::Mat out(ids.size(), CV_8UC3);
  for (int r = 0; r < ids.rows; ++r) {
    const uint8_t* in = ids.ptr<uint8_t>(r);
    auto* o = out.ptr<cv::Vec3b>(r);
    for (int c = 0; c < ids.cols; ++c) o[c] = lut[in[c]];
  }
  return out;
}

cv::Mat LabelsFromColors(const cv::Mat& bgr, const LabelSet& labels, UnknownColor policy,
                         const std::filesystem::path& source) {
  if (bgr.type() != CV_8UC3) {
    throw Error(source, "a colour label image must be 8-bit with 3 channels");
  }
  std::vector<std::pair<uint32_t, uint8_t>> palette;
  auto key = [](uint8_t r, uint8_t g, uint8_t b) { return (uint32_t{r} << 16) | (g << 8) | b; };
  for (const Label& l : labels.classes())
    palette.emplace_back(key(l.color[0], l.color[1], l.color[2]), l.id);
  if (labels.has_void()) {
    const Label& v = labels.at(labels.void_id());
    palette.emplace_back(key(v.color[0], v.color[1], v.color[2]), v.id);
  }
  const bool to_void = policy == UnknownColor::kVoid;
  if (to_void && !labels.has_void()) {
    throw Error(source,
                "label set '" + labels.name() + "' has no void label to map unknown colours to");
  }
  cv::Mat ids(bgr.size(), CV_8UC1);
  uint32_t last_key = ~0u;
  uint8_t last_id = 0;
  for (int r = 0; r < bgr.rows; ++r) {
    const auto* in = bgr.ptr<cv::Vec3b>(r);
    uint8_t* o = ids.ptr<uint8_t>(r);
    for (int c = 0; c < bgr.cols; ++c) {
      const uint32_t k = key(in[c][2], in[c][1], in[c][0]);
      if (k != last_key) {
        bool found = false;
        for (const auto& [pk, id] : palette) {
          if (pk == k) {
            last_id = id;
            found = true;
            break;
          }
        }
        if (!found) {
          if (!to_void) {
            std::ostringstream s;
            s << "pixel (x=" << c << ", y=" << r << ") has colour RGB(" << int(in[c][2]) << ","
              << int(in[c][1]) << "," << int(in[c][0]) << ") which is not in label set '"
              << labels.name() << "'";
            throw Error(source, s.str());
          }
          last_id = labels.void_id();
        }
        last_key = k;
      }
      o[c] = last_id;
    }
  }
  return ids;
}

cv::Mat ReadLabelIndexImage(const std::filesystem::path& path, const LabelSet& labels) {
  cv::Mat ids = ReadImage(path, ImageMode::kUnchanged);
  if (ids.type() != CV_8UC1) {
    throw Error(path, "an index label image must be 8-bit single-channel (found " +
                          std::to_string(ids.channels()) + " channels, depth " +
                          std::to_string(ids.elemSize1() * 8) + " bit)");
  }
  for (int r = 0; r < ids.rows; ++r) {
    const uint8_t* row = ids.ptr<uint8_t>(r);
    for (int c = 0; c < ids.cols; ++c) {
      const int id = row[c];
      if (!labels.IsClass(id) && !(labels.has_void() && id == labels.void_id())) {
        throw Error(path, "pixel (x=" + std::to_string(c) + ", y=" + std::to_string(r) +
                              ") has label id " + std::to_string(id) + ", not in label set '" +
                              labels.name() + "'");
      }
    }
  }
  return ids;
}

cv::Mat ReadLabelColorImage(const std::filesystem::path& path, const LabelSet& labels,
                            UnknownColor policy) {
  return LabelsFromColors(ReadImage(path, ImageMode::kColor), labels, policy, path);
}

cv::Mat ReadLabelImage(const std::filesystem::path& path, const LabelSet& labels) {
  cv::Mat image = ReadImage(path, ImageMode::kUnchanged);
  // Decoding again costs ~1 ms but reuses the reader that checks every id against the set.
  if (image.channels() == 1) return ReadLabelIndexImage(path, labels);
  if (image.type() == CV_8UC4) {
    cv::Mat bgr(image.size(), CV_8UC3);
    const int from_to[] = {0, 0, 1, 1, 2, 2};
    cv::mixChannels(&image, 1, &bgr, 1, from_to, 3);
    image = bgr;
  }
  return LabelsFromColors(image, labels, UnknownColor::kError, path);
}

}  // namespace semap
