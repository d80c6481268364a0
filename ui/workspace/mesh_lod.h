#pragma once
// Level of detail for large meshes: while the camera moves, the 3D view draws a proxy decimated
// by vertex clustering instead of the full mesh, and the full mesh again once it stops.

#include <Eigen/Core>
#include <cstddef>

#include "core/mesh.h"
#include "ui/workspace/mesh_coloring.h"

namespace semap::ui {

/// Meshes with more faces than this get a proxy: below it a software-rendered frame already
/// takes under ~50 ms (docs/viewer.md, Performance).
inline constexpr std::size_t kLodMinFaces = 300'000;
/// Faces the proxy aims at.
inline constexpr std::size_t kLodTargetFaces = 150'000;

/// Clustering bins per axis so that the proxy of `mesh` has about `target_faces` faces: a
/// surface of area A binned by cubes of side s occupies ~A / s^2 bins, each becoming a vertex,
/// and a triangulated surface has ~2 faces per vertex, so s = sqrt(2 A / target_faces). Each
/// count is in [1, 2048].
Eigen::Vector3i LodDivisions(const TriangleMesh& mesh, std::size_t target_faces);

struct MeshProxy {
  TriangleMesh mesh;
  MeshColors colors;
};

/// Vertex clustering on a grid of `divisions` bins over the mesh's bounds: each occupied bin
/// becomes one vertex at the mean of its vertices (with their mean colour when `colors` is per
/// vertex); a face survives when its corners fall into three different bins, once per bin
/// triple, with the colour of the first such face when `colors` is per face.
MeshProxy ClusterMesh(const TriangleMesh& mesh, const MeshColors& colors,
                      const Eigen::Vector3i& divisions);

}  // namespace semap::ui
