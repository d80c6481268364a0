#pragma once
// Fills a SceneRenderer from a SceneModel: the chosen mesh and the trajectory with frustums.

#include <optional>
#include <string>

#include "core/mesh.h"
#include "ui/mesh_coloring.h"
#include "ui/scene_model.h"
#include "ui/scene_renderer.h"

namespace semap::ui {

/// Index into model.meshes() of the mesh named `name` (empty: the first that supports
/// `coloring`, else the first); nullopt when the model has no mesh. Throws semap::Error
/// listing the meshes when `name` is not one of them.
std::optional<size_t> ChooseMesh(const SceneModel& model, const std::string& name,
                                 MeshColoring coloring);

/// Frustum spacing that keeps at most ~150 frustums on screen.
int FrustumStride(int num_frames);

/// Trajectory and frustums of `model` (nothing when it has no trajectory).
void ShowTrajectory(const SceneModel& model, SceneRenderer& scene);

/// What a picked voxel is: class, confidence, size and centre.
std::string DescribeVoxel(const SceneModel& model, const VoxelSet& voxels, int voxel);

/// What a picked mesh face is: class, confidence (when `face_confidence` has one per face),
/// coordinates and the nearest frame's camera.
std::string DescribeFace(const SceneModel& model, const TriangleMesh& mesh, int face,
                         const Vec3& point, const std::vector<float>& face_confidence = {});

}  // namespace semap::ui
