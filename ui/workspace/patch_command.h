#pragma once
// The undoable command of an image edit: an engine patch (edit/image_patch.h) on an image the
// workspace owns. The parts of one action (same merge key) merge into one patch.

#include <cstdint>
#include <functional>
#include <string>

#include "edit/image_patch.h"
#include "ui/workspace/command_stack.h"

namespace semap::ui {

class ImagePatchCommand : public Command {
 public:
  /// `image` must outlive the command; `changed` (may be empty) runs after every redo or undo
  /// with the patch that was written, e.g. to redraw those pixels.
  ImagePatchCommand(std::string name, cv::Mat* image, ImagePatch patch, std::uint64_t merge_key = 0,
                    std::function<void(const ImagePatch&)> changed = {})
      : name_(std::move(name)),
        image_(image),
        patch_(std::move(patch)),
        merge_key_(merge_key),
        changed_(std::move(changed)) {}

  std::string name() const override { return name_; }
  void Redo() override {
    patch_.Apply(*image_);
    if (changed_) changed_(patch_);
  }
  void Undo() override {
    patch_.Revert(*image_);
    if (changed_) changed_(patch_);
  }
  std::size_t bytes() const override { return sizeof(*this) + patch_.bytes(); }
  std::uint64_t merge_key() const override { return merge_key_; }
  bool MergeWith(Command& next) override {
    auto* other = dynamic_cast<ImagePatchCommand*>(&next);
    if (other == nullptr || other->image_ != image_) return false;
    patch_ = ImagePatch::Merge(patch_, other->patch_);
    return true;
  }
  const ImagePatch& patch() const { return patch_; }

 private:
  std::string name_;
  cv::Mat* image_;
  ImagePatch patch_;
  std::uint64_t merge_key_;
  std::function<void(const ImagePatch&)> changed_;
};

}  // namespace semap::ui
