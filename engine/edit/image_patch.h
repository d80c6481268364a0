#pragma once
// The pixels an edit changed in one single-channel image (CV_8UC1 labels or CV_16UC1 instance
// ids), as runs of consecutive pixels in row-major order with their values before and after.
// A patch costs memory in proportion to the pixels that changed, never a whole image; applying
// or reverting it touches only those pixels.

#include <cstddef>
#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>
#include <vector>

namespace semap {

class ImagePatch {
 public:
  ImagePatch() = default;

  /// Every pixel where `after` differs from `before` (same size and single-channel type).
  static ImagePatch Diff(const cv::Mat& before, const cv::Mat& after);
  /// Setting `pixels` (row-major offsets into `image`, any order, repeats allowed) to `value`;
  /// pixels that already hold it are left out. `image` is not changed.
  static ImagePatch Fill(const cv::Mat& image, std::vector<std::int32_t> pixels,
                         std::uint16_t value);
  /// Setting each of `pixels` to the value `source` holds there (same size and type as
  /// `image`), e.g. copying another labelling inside a stroke; unchanged pixels left out.
  static ImagePatch CopyFrom(const cv::Mat& image, std::vector<std::int32_t> pixels,
                             const cv::Mat& source);
  /// `earlier` then `later` as one patch: earlier's values before, later's after. Both must be
  /// of the same image; pixels that end where they began are dropped. Linear in their sizes.
  static ImagePatch Merge(const ImagePatch& earlier, const ImagePatch& later);

  /// Writes the after values; the image must be of the patch's size and type.
  void Apply(cv::Mat& image) const;
  /// Writes the before values.
  void Revert(cv::Mat& image) const;

  bool empty() const { return runs_.empty(); }
  /// Pixels changed.
  std::size_t pixels() const { return before_.size(); }
  /// Memory held, bytes.
  std::size_t bytes() const;
  cv::Size size() const { return size_; }
  int type() const { return type_; }
  /// Row-major offsets of the changed pixels, ascending.
  std::vector<std::int32_t> Offsets() const;
  /// The smallest rectangle holding the changed pixels (empty for an empty patch).
  cv::Rect Bounds() const;

  struct Run {
    std::int32_t offset = 0;  ///< row-major index of the first pixel
    std::int32_t length = 0;
  };

 private:
  /// `pixels` of `image` set to value_of(pixel), unchanged ones left out.
  template <class ValueOf>
  static ImagePatch Set(const cv::Mat& image, std::vector<std::int32_t> pixels, ValueOf value_of);
  void Write(cv::Mat& image, const std::vector<std::uint16_t>& values) const;
  void Add(std::int32_t offset, std::uint16_t before, std::uint16_t after);

  cv::Size size_;
  int type_ = -1;
  std::vector<Run> runs_;                      ///< ascending, disjoint, not adjacent
  std::vector<std::uint16_t> before_, after_;  ///< one per changed pixel, in run order
};

}  // namespace semap
