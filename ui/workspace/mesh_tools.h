#pragma once
// The 3D view's labelling tools (Label > Label the 3D model), without a display. They turn
// left-button input in the 3D view into MeshOps on the workspace's mesh annotation session:
//  - brush: while the button is down, the faces seen under a circle of `radius` view pixels
//    along the drag (one undo step per stroke); "through" also takes hidden faces;
//  - lasso: press, drag a closed outline, release: the faces seen inside it (or, through,
//    every face projecting inside);
//  - fill: a click fills the connected faces of the clicked face's label;
//  - plane: a click grows a region on the clicked face's plane (angle and distance tolerance);
//  - box: drag from one surface point to another: the world box over their footprint (the
//    world's vertical is -y, the datasets' camera convention) from box_floor_m above the lower
//    point up to box_height_m above it, shown while dragging, takes the faces whose centroid
//    lies inside on release; with Shift the box also reaches box_height_m below the points, so
//    that it takes the surface under them too;
//  - eyedropper: a click takes the clicked face's class.
// What "seen" means is decided by a face buffer of the view (semantic3d/face_buffer.h), rendered
// at the press from the camera the view shows (PinholeOfView), so the tools take exactly the
// faces under the cursor on screen. [ and ] shrink and grow the brush (the box's height in box
// mode); a press with Ctrl is
// left to the camera (it turns the view).

#include <cstdint>
#include <optional>
#include <set>
#include <string>

#include "edit/mesh_ops.h"
#include "ui/workspace/tool.h"

namespace semap::ui {

struct MeshToolSettings {
  enum class Mode { kBrush, kLasso, kFill, kPlane, kBox, kEyedropper } mode = Mode::kBrush;
  double radius_px = 15;  ///< brush
  bool through = false;   ///< brush, lasso: hidden faces too
  double angle_deg = 10;  ///< plane
  double distance_m = 0.1;
  double box_height_m = 2.5;     ///< box: how far it reaches above the lower point
  double box_floor_m = 0.1;      ///< box: its floor above the lower point (keeps the road out)
  std::set<int> hidden_classes;  ///< not drawn, not taken (Workspace::SetHiddenClasses)
};
const char* MeshToolModeName(MeshToolSettings::Mode mode);

/// The world box of the box tool dragged from surface point `a` to `b` (see above); `below`:
/// Shift's box, reaching under the points as well.
std::pair<Eigen::Vector3d, Eigen::Vector3d> DraggedBox(const Eigen::Vector3d& a,
                                                       const Eigen::Vector3d& b,
                                                       const MeshToolSettings& settings,
                                                       bool below);

class MeshLabelTool : public Tool {
 public:
  explicit MeshLabelTool(Workspace& workspace) : Tool(workspace) {}
  std::string name() const override { return "label 3D"; }
  bool OnSceneInput(const SceneInput& input) override;
  ToolPreview ScenePreview() const override;
  bool OnKey(int key, bool shift) override;

 private:
  /// The view's face buffer at the press: the session mesh seen by the input's camera.
  bool MakeView(const SceneInput& input);
  /// The face under `pixel` in the view made at the press, else the nearest within 4 pixels;
  /// -1 when none.
  int FaceAt(cv::Point2d pixel) const;
  /// The world point of the surface under `pixel` in the view made at the press (the nearest
  /// one drawn within 4 pixels), nullopt when none.
  std::optional<Eigen::Vector3d> SurfaceAt(cv::Point2d pixel) const;
  /// The box tool's box with its corner under `pixel`; false when no surface is there.
  bool DragBox(cv::Point2d pixel);

  std::optional<MeshView> view_;
  std::vector<cv::Point2d> path_;  ///< the lasso's outline or the stroke so far
  std::optional<cv::Point2d> cursor_;
  std::uint64_t stroke_ = 0;
  struct Box {
    Eigen::Vector3d anchor, min, max;  ///< the press's surface point, the box so far
    bool below = false;
    ToolPreview::Segments outline;  ///< its edges in the view
  };
  std::optional<Box> box_;
};

}  // namespace semap::ui
