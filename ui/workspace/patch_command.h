#pragma once
// The undoable command of an edit: engine patches (edit/image_patch.h), one per image the
// workspace owns (a frame's labels and its instances). The parts of one action (same merge
// key, same images) merge into one patch per image.

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "edit/image_patch.h"
#include "ui/workspace/command_stack.h"

namespace semap::ui {

class PatchCommand : public Command {
 public:
  using Part = std::pair<cv::Mat*, ImagePatch>;
  /// The images must outlive the command; `changed` (may be empty) runs after every redo or
  /// undo with the parts that were written, e.g. to redraw those pixels.
  PatchCommand(std::string name, std::vector<Part> parts, std::uint64_t merge_key = 0,
               std::function<void(const std::vector<Part>&)> changed = {})
      : name_(std::move(name)),
        parts_(std::move(parts)),
        merge_key_(merge_key),
        changed_(std::move(changed)) {}

  std::string name() const override { return name_; }
  void Redo() override {
    for (const auto& [image, patch] : parts_) patch.Apply(*image);
    if (changed_) changed_(parts_);
  }
  void Undo() override {
    for (auto it = parts_.rbegin(); it != parts_.rend(); ++it) it->second.Revert(*it->first);
    if (changed_) changed_(parts_);
  }
  std::size_t bytes() const override {
    std::size_t bytes = sizeof(*this);
    for (const auto& part : parts_) bytes += part.second.bytes();
    return bytes;
  }
  std::uint64_t merge_key() const override { return merge_key_; }
  bool MergeWith(Command& next) override {
    auto* other = dynamic_cast<PatchCommand*>(&next);
    if (other == nullptr || other->parts_.size() != parts_.size()) return false;
    for (size_t i = 0; i < parts_.size(); ++i) {
      if (other->parts_[i].first != parts_[i].first) return false;
    }
    for (size_t i = 0; i < parts_.size(); ++i) {
      parts_[i].second = ImagePatch::Merge(parts_[i].second, other->parts_[i].second);
    }
    return true;
  }
  const std::vector<Part>& parts() const { return parts_; }

 private:
  std::string name_;
  std::vector<Part> parts_;
  std::uint64_t merge_key_;
  std::function<void(const std::vector<Part>&)> changed_;
};

}  // namespace semap::ui
