#pragma once
// Label taxonomies are data: resources/labels/<name>.json (format in docs/file-formats.md).

#include <array>
#include <cstdint>
#include <filesystem>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <vector>

namespace semap {

using Rgb = std::array<uint8_t, 3>;

struct Label {
  uint8_t id = 0;
  std::string name;
  Rgb color{};
  bool is_void = false;  ///< excluded from training and scores
  /// Objects of the class are counted one by one (vehicles, people): hand labels give each its
  /// own instance id.
  bool countable = false;
};

/// A set of classes with ids 0..num_classes()-1 and at most one void label (any other id,
/// conventionally 255). Immutable after loading; safe to share between threads.
class LabelSet {
 public:
  /// Reads a label-set JSON file; throws semap::Error naming the file on any problem
  /// (duplicate ids or names, non-contiguous class ids, bad colours).
  static LabelSet FromFile(const std::filesystem::path& path);
  /// Loads resources/labels/<name>.json: "road13", "kitti10", "camvid11", "object4".
  static LabelSet Load(const std::string& name);
  /// Whether `name` is one of Semap's label sets: a plain name (letters, digits, '_') whose
  /// resources/labels/<name>.json exists. Readers of files that name a set check it, so that an
  /// unknown name is reported against the file that holds it.
  static bool Exists(const std::string& name);

  const std::string& name() const { return name_; }
  int num_classes() const { return static_cast<int>(classes_.size()); }
  const std::vector<Label>& classes() const { return classes_; }
  const Label& at(int id) const;  ///< a class or the void label; throws semap::Error otherwise
  bool has_void() const { return void_label_.has_value(); }
  uint8_t void_id() const;  ///< throws semap::Error when the set has no void label
  bool IsClass(int id) const { return id >= 0 && id < num_classes(); }

  std::optional<uint8_t> IdOf(const std::string& name) const;
  uint8_t IdOfOrThrow(const std::string& name) const;
  std::optional<uint8_t> IdOfColor(const Rgb& color) const;

 private:
  std::string name_;
  std::vector<Label> classes_;
  std::optional<Label> void_label_;
};

/// A many-to-one map between two label sets by class name, from
/// resources/labels/mappings/<from>_to_<to>.json. Classes without a target map to void.
class LabelMapping {
 public:
  static LabelMapping Load(const LabelSet& from, const LabelSet& to);
  static LabelMapping FromFile(const std::filesystem::path& path, const LabelSet& from,
                               const LabelSet& to);
  uint8_t Map(uint8_t from_id) const { return table_[from_id]; }
  /// Maps a CV_8UC1 label image; ids outside the source set map to the target's void.
  cv::Mat Apply(const cv::Mat& labels) const;

 private:
  std::array<uint8_t, 256> table_{};
};

}  // namespace semap
