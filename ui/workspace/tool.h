#pragma once
// Tools turn input into workspace changes. The views forward input to the workspace's active
// tool in the workspace's own coordinates (frame pixels, 3D picks) and draw what the workspace
// holds; a tool never touches a widget, so it is tested without a display.

#include <opencv2/core/types.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ui/workspace/pick.h"
#include "ui/workspace/view_camera.h"

namespace semap::ui {

class Workspace;

/// A pointer event in the image view, at a pixel of the current frame (x right, y down; the
/// centre of pixel (u, v) is at (u, v)).
struct ImageInput {
  enum class Type { kPress, kMove, kRelease, kDoubleClick } type = Type::kPress;
  cv::Point2d pixel;
  bool left = true;  ///< the left button (else the right one); kMove: held down
  bool shift = false, control = false;
};

/// What a tool wants drawn over the image while it works, in frame pixels.
struct ToolPreview {
  std::vector<cv::Point2d> path;  ///< polygon vertices placed so far
  bool closed = false;            ///< draw `path` as a closed polygon
  std::optional<cv::Point2d> cursor;
  double radius = 0;  ///< > 0: a brush circle around the cursor
  using Segments = std::vector<std::pair<cv::Point2d, cv::Point2d>>;
  Segments segments;  ///< lines to draw besides (a box's edges)
};

/// A pointer event in the 3D view, at a pixel of the view (device pixels from the top-left
/// corner), with the camera the view shows and its size, so that a tool can see what the user
/// sees (ui/workspace/view_camera.h PinholeOfView).
struct SceneInput {
  enum class Type { kPress, kMove, kRelease } type = Type::kPress;
  cv::Point2d pixel;
  ViewCamera camera;
  int width = 0, height = 0;
  bool shift = false, control = false;
};

class Tool {
 public:
  explicit Tool(Workspace& workspace) : workspace_(workspace) {}
  virtual ~Tool() = default;
  /// "inspect", "brush"...
  virtual std::string name() const = 0;
  /// Input in the image view; returns whether the tool used it.
  virtual bool OnImage(const ImageInput& input) {
    (void)input;
    return false;
  }
  /// A click in the 3D view; returns whether the tool used it.
  virtual bool OnScenePick(const ScenePick& pick) {
    (void)pick;
    return false;
  }
  /// Left-button input in the 3D view; a tool that takes the press gets the moves and the
  /// release (the camera does not turn meanwhile). Returns whether the tool used it.
  virtual bool OnSceneInput(const SceneInput& input) {
    (void)input;
    return false;
  }
  /// What the tool wants drawn over the 3D view, in view pixels.
  virtual ToolPreview ScenePreview() const { return {}; }
  /// A key (Qt::Key values), with Shift held or not; returns whether the tool used it.
  virtual bool OnKey(int key, bool shift) {
    (void)key;
    (void)shift;
    return false;
  }
  virtual ToolPreview Preview() const { return {}; }

 protected:
  Workspace& workspace_;
};

/// The default tool: a click reports what is under it (class, confidence, depth, coordinates).
/// A click on a surface in 3D (mesh, voxel, map cell) also places a marker there, and reports
/// the distance to the previous marker (point-to-point measuring); Escape removes the markers.
class InspectTool : public Tool {
 public:
  using Tool::Tool;
  std::string name() const override { return "inspect"; }
  bool OnImage(const ImageInput& input) override;
  bool OnScenePick(const ScenePick& pick) override;
  bool OnKey(int key, bool shift) override;
};

}  // namespace semap::ui
