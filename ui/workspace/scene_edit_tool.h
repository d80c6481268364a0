#pragma once
// The 3D view's scene editing tool (Edit > Edit the scene), without a display. It turns input
// into scene edits on the workspace's SceneEditSession:
//  - a click on a vehicle selects it, in 3D or in the image (through a face buffer of the
//    edited scene in the frame's camera); a click on the ground in 3D remembers the point for
//    Insert;
//  - a left drag that starts on the selected vehicle moves it on the ground plane, shown as
//    its box while dragging, one edit on release;
//  - arrow keys move the selection 0.1 m (Shift: 1 m) along the world's x (left, right) and z
//    (up: forward, down: back); R turns it 5 degrees to the left, Shift+R to the right;
//    Delete removes it.
// Duplicate and insert are the window's actions (SceneEditSession::Apply).

#include <Eigen/Core>
#include <optional>
#include <string>

#include "ui/workspace/tool.h"

namespace semap::ui {

class SceneEditTool : public Tool {
 public:
  explicit SceneEditTool(Workspace& workspace) : Tool(workspace) {}
  std::string name() const override { return "edit scene"; }
  bool OnImage(const ImageInput& input) override;
  bool OnScenePick(const ScenePick& pick) override;
  bool OnSceneInput(const SceneInput& input) override;
  ToolPreview ScenePreview() const override;
  bool OnKey(int key, bool shift) override;

  /// The ground point last clicked (where Insert puts a vehicle), if any.
  const std::optional<Eigen::Vector3d>& ground_point() const { return ground_point_; }

 private:
  /// Moves or turns the selection by one edit; reports what happened.
  void Edit(const Eigen::Vector3d& translate, double rotate_deg);

  std::optional<Eigen::Vector3d> ground_point_;
  struct Drag {
    uint32_t instance = 0;
    double ground_y = 0;  ///< the plane it slides on: its bottom
    Eigen::Vector3d start = Eigen::Vector3d::Zero(), now = Eigen::Vector3d::Zero();
    PinholeCamera camera;
    Pose world_from_cam;
  };
  std::optional<Drag> drag_;
};

/// Where the ray through `pixel` of a camera meets the horizontal plane y = ground_y (y down);
/// nullopt when it runs parallel to it or the plane lies behind the camera.
std::optional<Eigen::Vector3d> RayOnGround(const PinholeCamera& camera, const Pose& world_from_cam,
                                           cv::Point2d pixel, double ground_y);

}  // namespace semap::ui
