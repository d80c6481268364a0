#pragma once
// What the user chose to see: layers, the mesh and its colouring, the octree cut, the image
// view's composition. The workspace holds it (widgets show it, ViewSettings persists it).

#include <array>
#include <string>

#include "ui/workspace/image_compose.h"
#include "ui/workspace/mesh_coloring.h"
#include "ui/workspace/voxel_layer.h"

namespace semap::ui {

/// kPoints: the current frame's LiDAR scan (ui/workspace/scan_layer.h).
enum class SceneLayer { kMesh, kTrajectory, kFrustums, kOctree, kGroundMap, kPoints };
inline constexpr int kNumSceneLayers = 6;

/// How the 3D camera moves with the frames: left alone, behind and above the vehicle (chase),
/// or through the frame's own camera (first person).
enum class CameraFollow { kFree, kChase, kFirstPerson };

struct ViewState {
  std::array<bool, kNumSceneLayers> layers = {true, true, true, true, true, true};
  /// The mesh shown, by SceneModel::meshes() name; "" = ChooseMesh's pick for the colouring.
  std::string mesh;
  MeshColoring coloring = MeshColoring::kLabel;
  VoxelLayerOptions octree;
  bool octree_by_confidence = false;
  ImageViewOptions image;
  CameraFollow follow = CameraFollow::kFree;
  /// A left drag in 3D turns the view about the eye (first person) instead of about the focal
  /// point (the turntable).
  bool drag_looks_around = false;
  /// The overhead view shows the synthetic world's labels seen from above instead of the map.
  bool overhead_truth = false;

  bool visible(SceneLayer layer) const { return layers[static_cast<int>(layer)]; }
  void set_visible(SceneLayer layer, bool on) { layers[static_cast<int>(layer)] = on; }
};

}  // namespace semap::ui
