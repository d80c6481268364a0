#pragma once
// The hand-labelling tools of the image view. Each turns pointer input on frame pixels into
// LabelOps on the workspace's annotation session: one mouse press is one undo step (a stroke's
// segments merge), and the whole action is journalled when it ends. Display-free: tested by
// feeding ImageInputs.

#include <cstdint>
#include <string>
#include <vector>

#include "edit/label_ops.h"
#include "ui/workspace/tool.h"

namespace semap::ui {

class AnnotationSession;

/// The settings the labelling tools share (the labels dock shows them).
struct LabelToolSettings {
  double radius = 6;  ///< brush, eraser and "take from" strokes, pixels
  Protection protection;
  std::string take_source = "prediction";  ///< "prediction" or "gt"
  SuperpixelScale scale = SuperpixelScale::kMedium;
  static constexpr double kMinRadius = 0.5, kMaxRadius = 200;
  /// Radius one step larger or smaller (x 1.25), within the limits.
  void Grow(int steps);
};

class LabelTool : public Tool {
 public:
  using Tool::Tool;

 protected:
  /// The session, or null when the workspace is not labelling.
  AnnotationSession* session() const;
  const LabelToolSettings& settings() const;
  /// An op of `kind` with the settings, label and instance filled in.
  LabelOp MakeOp(LabelOp::Kind kind) const;
  static std::uint64_t NextStroke();
};

/// Round brush strokes: paint the current class, erase (paint void), or take the labels of
/// another source under the stroke. [ and ] change the radius.
class BrushTool : public LabelTool {
 public:
  enum class Mode { kPaint, kErase, kTake };
  BrushTool(Workspace& workspace, Mode mode) : LabelTool(workspace), mode_(mode) {}
  std::string name() const override;
  bool OnImage(const ImageInput& input) override;
  bool OnKey(int key, bool shift) override;
  ToolPreview Preview() const override;

 private:
  Mode mode_;
  LabelOp stroke_;
  std::uint64_t stroke_id_ = 0;  ///< 0: no stroke in progress
  std::optional<cv::Point2d> cursor_;
};

/// Polygons: a click places a vertex; Enter or a double-click closes and fills it (the current
/// class, or, taking, another source's labels inside it); Backspace drops the last vertex;
/// Escape drops the polygon.
class PolygonTool : public LabelTool {
 public:
  PolygonTool(Workspace& workspace, bool take) : LabelTool(workspace), take_(take) {}
  std::string name() const override { return take_ ? "take (polygon)" : "polygon"; }
  bool OnImage(const ImageInput& input) override;
  bool OnKey(int key, bool shift) override;
  ToolPreview Preview() const override;

 private:
  void Close();
  bool take_;
  std::vector<cv::Point2d> vertices_;
  std::optional<cv::Point2d> cursor_;
};

/// A click fills the superpixel under it at the settings' scale; a drag fills every superpixel
/// it crosses, as one step.
class SuperpixelTool : public LabelTool {
 public:
  using LabelTool::LabelTool;
  std::string name() const override { return "superpixel"; }
  bool OnImage(const ImageInput& input) override;

 private:
  LabelOp stroke_;
  std::uint64_t stroke_id_ = 0;
};

/// A click fills the 4-connected region of one label under it.
class FloodTool : public LabelTool {
 public:
  using LabelTool::LabelTool;
  std::string name() const override { return "flood"; }
  bool OnImage(const ImageInput& input) override;
};

/// A click makes the class under it the current one.
class EyedropperTool : public LabelTool {
 public:
  using LabelTool::LabelTool;
  std::string name() const override { return "eyedropper"; }
  bool OnImage(const ImageInput& input) override;
};

}  // namespace semap::ui
