#pragma once
// The 3D scene (mesh, trajectory, camera frustums, current-frame highlight, octree voxels, the
// ground map, a LiDAR scan) as VTK actors in one renderer, shared by the interactive 3D view and
// offscreen rendering. VTK types stay in the .cc file.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/mesh.h"
#include "core/pose.h"
#include "ui/workspace/ground_map_layer.h"
#include "ui/workspace/mesh_coloring.h"
#include "ui/workspace/pick.h"
#include "ui/workspace/scan_layer.h"
#include "ui/workspace/tool.h"
#include "ui/workspace/view_camera.h"
#include "ui/workspace/view_state.h"
#include "ui/workspace/voxel_layer.h"

class vtkRenderer;

namespace semap::ui {

class SceneRenderer {
 public:
  SceneRenderer();
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  vtkRenderer* renderer();

  /// Replaces the mesh (an empty mesh removes it).
  void SetMesh(const TriangleMesh& mesh, const MeshColors& colors);
  void SetMeshColors(const MeshColors& colors);
  /// Replaces the octree's cubes: occupied ones by class (`palette`, one RGB per label id
  /// 0..255) or by confidence (ConfidenceColor), free ones translucent grey. An empty set
  /// removes them.
  void SetVoxels(const VoxelSet& voxels, const std::vector<Rgb>& palette, bool by_confidence);
  const VoxelSet& voxels() const;
  /// Replaces the LiDAR scan's points (an empty scan removes them).
  void SetScan(const ScanPoints& scan);
  /// Replaces the ground map's textured tiles (nullptr removes them).
  void SetGroundMap(const GroundMapLayer* layer);
  /// While true a mesh of more than kLodMinFaces faces is drawn through its decimated proxy
  /// (built on first use, ui/mesh_lod.h), and more than kVoxelProxyCubes occupied cubes through
  /// their merged cubes (CoarsenVoxels, without free space); the 3D view sets it while the
  /// camera moves.
  void SetInteractive(bool interactive);
  /// Faces of the proxy drawn while interactive (0: none, the mesh is small or absent).
  size_t proxy_faces() const;
  /// Cubes of the octree's proxy drawn while interactive (0: none, the octree is small).
  size_t proxy_cubes() const;
  static constexpr size_t kVoxelProxyCubes = 20000;
  /// Trajectory lines, one per piece ([first, end) frame ranges, e.g. an area's drives; empty:
  /// one through all), and one frustum per `frustum_every` frames, `frustum_m` deep.
  void SetTrajectory(const std::vector<Pose>& world_from_cam, const PinholeCamera& intrinsics,
                     double frustum_m = 1.0, int frustum_every = 1,
                     const std::vector<std::pair<int, int>>& pieces = {});
  /// Draws frame `frame`'s frustum large and yellow; -1 removes the highlight.
  void HighlightFrame(int frame);
  /// Pick markers (at most two): cyan dots, and with two the line between them labelled with
  /// its length in metres. Always drawn; never picked.
  void SetMarkers(const std::vector<Vec3>& markers);
  /// A tool's outline over the view (ToolPreview, in view pixels from the top-left of a view
  /// `view_height` pixels high): the path (closed when asked) and the brush circle.
  void SetOverlay(const ToolPreview& preview, int view_height);
  void SetLayerVisible(SceneLayer layer, bool visible);
  bool HasLayer(SceneLayer layer) const;

  void SetCamera(const ViewCamera& camera);
  ViewCamera GetCamera() const;
  /// Looks at everything shown from above and behind the trajectory's start.
  void ResetCamera();

  /// What is under display pixel (x, y) (origin bottom-left as VTK has it).
  ScenePick Pick(int x, int y);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace semap::ui
