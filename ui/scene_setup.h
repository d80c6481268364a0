#pragma once
// Draws a workspace's layers into a VTK scene: the one place the sequence "mesh and its
// colours, ground map, octree voxels, trajectory and frustums, LiDAR scan, layer visibility" is
// written. The 3D view, `semap render` and the view benchmark all use it.

#include "ui/scene_renderer.h"
#include "ui/workspace/workspace.h"

namespace semap::ui {

void ShowMesh(const Workspace& workspace, SceneRenderer& scene);
void ShowVoxels(const Workspace& workspace, SceneRenderer& scene);
void ShowGroundMap(const Workspace& workspace, SceneRenderer& scene);
/// The current frame's LiDAR scan.
void ShowScan(const Workspace& workspace, SceneRenderer& scene);
/// Trajectory and frustums (nothing when the model has none).
void ShowTrajectory(const Workspace& workspace, SceneRenderer& scene);
/// Each layer's visibility from the workspace's view.
void ShowLayerVisibility(const Workspace& workspace, SceneRenderer& scene);
/// All of the above.
void ShowWorkspace(const Workspace& workspace, SceneRenderer& scene);

}  // namespace semap::ui
