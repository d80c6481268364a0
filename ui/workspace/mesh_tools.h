#pragma once
// The 3D view's labelling tools (Label > Label the 3D model), without a display. They turn
// left-button input in the 3D view into MeshOps on the workspace's mesh annotation session:
//  - brush: while the button is down, the faces seen under a circle of `radius` view pixels
//    along the drag (one undo step per stroke); "through" also takes hidden faces;
//  - lasso: press, drag a closed outline, release: the faces seen inside it (or, through,
//    every face projecting inside);
//  - fill: a click fills the connected faces of the clicked face's label;
//  - plane: a click grows a region on the clicked face's plane (angle and distance tolerance);
//  - eyedropper: a click takes the clicked face's class.
// What "seen" means is decided by a face buffer of the view (semantic3d/face_buffer.h), rendered
// at the press from the camera the view shows (PinholeOfView), so the tools take exactly the
// faces under the cursor on screen. [ and ] shrink and grow the brush; a press with Ctrl is
// left to the camera (it turns the view).

#include <cstdint>
#include <optional>
#include <set>
#include <string>

#include "edit/mesh_ops.h"
#include "ui/workspace/tool.h"

namespace semap::ui {

struct MeshToolSettings {
  enum class Mode { kBrush, kLasso, kFill, kPlane, kEyedropper } mode = Mode::kBrush;
  double radius_px = 15;  ///< brush
  bool through = false;   ///< brush, lasso: hidden faces too
  double angle_deg = 10;  ///< plane
  double distance_m = 0.1;
  std::set<int> hidden_classes;  ///< not drawn, not taken (Workspace::SetHiddenClasses)
};
const char* MeshToolModeName(MeshToolSettings::Mode mode);

class MeshLabelTool : public Tool {
 public:
  explicit MeshLabelTool(Workspace& workspace) : Tool(workspace) {}
  std::string name() const override { return "label 3D"; }
  bool OnSceneInput(const SceneInput& input) override;
  ToolPreview ScenePreview() const override;
  bool OnKey(int key) override;

 private:
  /// The view's face buffer at the press: the session mesh seen by the input's camera.
  bool MakeView(const SceneInput& input);
  /// The face under `pixel` in the view made at the press, else the nearest within 4 pixels;
  /// -1 when none.
  int FaceAt(cv::Point2d pixel) const;

  std::optional<MeshView> view_;
  std::vector<cv::Point2d> path_;  ///< the lasso's outline or the stroke so far
  std::optional<cv::Point2d> cursor_;
  std::uint64_t stroke_ = 0;
};

}  // namespace semap::ui
