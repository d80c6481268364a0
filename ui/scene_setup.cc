#include "ui/scene_setup.h"

#include <algorithm>

namespace semap::ui {

void ShowMesh(const Workspace& workspace, SceneRenderer& scene) {
  const auto layer = workspace.mesh();
  if (layer == nullptr) {
    scene.SetMesh(TriangleMesh(), {});
  } else {
    scene.SetMesh(*layer->mesh, layer->colors);
  }
}

void ShowVoxels(const Workspace& workspace, SceneRenderer& scene) {
  if (!workspace.is_open()) return;
  scene.SetVoxels(workspace.voxels(), LabelPalette(workspace.model().labels()),
                  workspace.view().octree_by_confidence);
}

void ShowGroundMap(const Workspace& workspace, SceneRenderer& scene) {
  scene.SetGroundMap(workspace.ground_map());
}

void ShowScan(const Workspace& workspace, SceneRenderer& scene) { scene.SetScan(workspace.scan()); }

void ShowTrajectory(const Workspace& workspace, SceneRenderer& scene) {
  if (!workspace.is_open()) return;
  const SceneModel& model = workspace.model();
  PinholeCamera intrinsics;
  if (model.dataset()) intrinsics = model.dataset()->rig().left;
  const auto& poses = model.trajectory();
  const int n = static_cast<int>(poses.size());
  const int stride = FrustumStride(n);
  // Frustums about half as deep as the gap between drawn ones, so that they do not overlap.
  const double spacing = n > 1 ? PathLength(poses) / (n - 1) * stride : 1.0;
  scene.SetTrajectory(poses, intrinsics, std::clamp(0.5 * spacing, 0.3, 2.0), stride,
                      model.TrajectoryPieces());
}

void ShowLayerVisibility(const Workspace& workspace, SceneRenderer& scene) {
  for (int i = 0; i < kNumSceneLayers; ++i) {
    const auto layer = static_cast<SceneLayer>(i);
    scene.SetLayerVisible(layer, workspace.view().visible(layer));
  }
}

void ShowWorkspace(const Workspace& workspace, SceneRenderer& scene) {
  ShowLayerVisibility(workspace, scene);
  ShowMesh(workspace, scene);
  ShowGroundMap(workspace, scene);
  ShowVoxels(workspace, scene);
  ShowTrajectory(workspace, scene);
  ShowScan(workspace, scene);
  scene.SetMarkers(workspace.markers());
}

}  // namespace semap::ui
