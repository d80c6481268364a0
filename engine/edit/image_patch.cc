#include "edit/image_patch.h"

#include <algorithm>

#include "core/error.h"

namespace semap {

namespace {

void CheckImage(const cv::Mat& image) {
  SEMAP_CHECK((image.type() == CV_8UC1 || image.type() == CV_16UC1) && image.isContinuous())
      << "patches are of continuous CV_8UC1 or CV_16UC1 images, got type " << image.type();
}

std::uint16_t Get(const cv::Mat& image, std::int32_t offset) {
  return image.type() == CV_8UC1 ? image.ptr<std::uint8_t>()[offset]
                                 : image.ptr<std::uint16_t>()[offset];
}

void SortUnique(std::vector<std::int32_t>& pixels) {
  // The tools' sets come sorted: then only the repeats go.
  if (!std::is_sorted(pixels.begin(), pixels.end())) std::sort(pixels.begin(), pixels.end());
  pixels.erase(std::unique(pixels.begin(), pixels.end()), pixels.end());
}

}  // namespace

void ImagePatch::Add(std::int32_t offset, std::uint16_t before, std::uint16_t after) {
  if (!runs_.empty() && runs_.back().offset + runs_.back().length == offset) {
    ++runs_.back().length;
  } else {
    runs_.push_back({offset, 1});
  }
  before_.push_back(before);
  after_.push_back(after);
}

ImagePatch ImagePatch::Diff(const cv::Mat& before, const cv::Mat& after) {
  CheckImage(before);
  SEMAP_CHECK(before.size() == after.size() && before.type() == after.type());
  ImagePatch patch;
  patch.size_ = before.size();
  patch.type_ = before.type();
  const auto n = static_cast<std::int32_t>(before.total());
  for (std::int32_t i = 0; i < n; ++i) {
    const std::uint16_t a = Get(before, i), b = Get(after, i);
    if (a != b) patch.Add(i, a, b);
  }
  return patch;
}

template <class ValueOf>
ImagePatch ImagePatch::Set(const cv::Mat& image, std::vector<std::int32_t> pixels,
                           ValueOf value_of) {
  CheckImage(image);
  SortUnique(pixels);
  ImagePatch patch;
  patch.size_ = image.size();
  patch.type_ = image.type();
  const auto n = static_cast<std::int32_t>(image.total());
  SEMAP_CHECK(pixels.empty() || (pixels.front() >= 0 && pixels.back() < n))
      << "pixels " << pixels.front() << ".." << pixels.back() << " outside an image of " << n;
  patch.before_.reserve(pixels.size());
  patch.after_.reserve(pixels.size());
  for (const std::int32_t p : pixels) {
    const std::uint16_t old = Get(image, p), value = value_of(p);
    if (old != value) patch.Add(p, old, value);
  }
  patch.before_.shrink_to_fit();  // the patch's memory is what changed
  patch.after_.shrink_to_fit();
  return patch;
}

ImagePatch ImagePatch::Fill(const cv::Mat& image, std::vector<std::int32_t> pixels,
                            std::uint16_t value) {
  return Set(image, std::move(pixels), [value](std::int32_t) { return value; });
}

ImagePatch ImagePatch::CopyFrom(const cv::Mat& image, std::vector<std::int32_t> pixels,
                                const cv::Mat& source) {
  SEMAP_CHECK(source.size() == image.size() && source.type() == image.type() &&
              source.isContinuous());
  return Set(image, std::move(pixels), [&source](std::int32_t p) { return Get(source, p); });
}

ImagePatch ImagePatch::Merge(const ImagePatch& earlier, const ImagePatch& later) {
  if (earlier.empty()) return later;
  if (later.empty()) return earlier;
  SEMAP_CHECK(earlier.size_ == later.size_ && earlier.type_ == later.type_)
      << "merging patches of different images";
  ImagePatch merged;
  merged.size_ = earlier.size_;
  merged.type_ = earlier.type_;
  // Walk both pixel lists in offset order.
  struct Cursor {
    const ImagePatch& patch;
    std::size_t run = 0, in_run = 0, value = 0;
    bool done() const { return run >= patch.runs_.size(); }
    std::int32_t offset() const { return patch.runs_[run].offset + static_cast<int>(in_run); }
    void Next() {
      ++value;
      if (++in_run == static_cast<std::size_t>(patch.runs_[run].length)) {
        ++run;
        in_run = 0;
      }
    }
  };
  Cursor a{earlier}, b{later};
  auto add = [&](std::int32_t offset, std::uint16_t before, std::uint16_t after) {
    if (before != after) merged.Add(offset, before, after);
  };
  while (!a.done() || !b.done()) {
    if (b.done() || (!a.done() && a.offset() < b.offset())) {
      add(a.offset(), earlier.before_[a.value], earlier.after_[a.value]);
      a.Next();
    } else if (a.done() || b.offset() < a.offset()) {
      add(b.offset(), later.before_[b.value], later.after_[b.value]);
      b.Next();
    } else {  // both changed the pixel: it began as earlier found it, ends as later left it
      add(a.offset(), earlier.before_[a.value], later.after_[b.value]);
      a.Next();
      b.Next();
    }
  }
  return merged;
}

void ImagePatch::Write(cv::Mat& image, const std::vector<std::uint16_t>& values) const {
  if (empty()) return;
  CheckImage(image);
  SEMAP_CHECK(image.size() == size_ && image.type() == type_)
      << "patch of " << size_.width << "x" << size_.height << " applied to " << image.cols << "x"
      << image.rows;
  std::size_t v = 0;
  if (type_ == CV_8UC1) {
    auto* data = image.ptr<std::uint8_t>();
    for (const Run& run : runs_) {
      for (std::int32_t i = 0; i < run.length; ++i) {
        data[run.offset + i] = static_cast<std::uint8_t>(values[v++]);
      }
    }
  } else {
    auto* data = image.ptr<std::uint16_t>();
    for (const Run& run : runs_) {
      for (std::int32_t i = 0; i < run.length; ++i) data[run.offset + i] = values[v++];
    }
  }
}

void ImagePatch::Apply(cv::Mat& image) const { Write(image, after_); }

void ImagePatch::Revert(cv::Mat& image) const { Write(image, before_); }

std::size_t ImagePatch::bytes() const {
  return sizeof(*this) + runs_.capacity() * sizeof(Run) +
         (before_.capacity() + after_.capacity()) * sizeof(std::uint16_t);
}

cv::Rect ImagePatch::Bounds() const {
  if (runs_.empty()) return {};
  const int w = size_.width;
  int x0 = w, x1 = -1;
  for (const Run& run : runs_) {
    const int x = run.offset % w;
    // A run may wrap past the end of a row: then it spans every column.
    if (x + run.length > w) {
      x0 = 0;
      x1 = w - 1;
      break;
    }
    x0 = std::min(x0, x);
    x1 = std::max(x1, x + run.length - 1);
  }
  const int y0 = runs_.front().offset / w;
  const int y1 = (runs_.back().offset + runs_.back().length - 1) / w;
  return {x0, y0, x1 - x0 + 1, y1 - y0 + 1};
}

std::vector<std::int32_t> ImagePatch::Offsets() const {
  std::vector<std::int32_t> offsets;
  offsets.reserve(pixels());
  for (const Run& run : runs_) {
    for (std::int32_t i = 0; i < run.length; ++i) offsets.push_back(run.offset + i);
  }
  return offsets;
}

}  // namespace semap
