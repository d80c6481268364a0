#pragma once
// Covering holes of a mesh with CGAL's hole triangulation (private to semantic3d): the void
// patches of export-gt and the ground left under a vehicle a scene edit took away.

#include <Eigen/Core>
#include <vector>

#include "core/mesh.h"

namespace semap {

/// Triangles over the polyline through `mesh`'s vertices `loop` (closed from its last vertex to
/// its first), as indices into `mesh.vertices`: CGAL's minimal-area triangulation of the
/// polyline, else a fan from its first vertex.
std::vector<Eigen::Vector3i> TriangulatePolyline(const TriangleMesh& mesh,
                                                 const std::vector<int>& loop);

/// Fills the closed hole bounded by `loop` (vertex indices, in order) with a refined and faired
/// patch (CGAL's triangulate_refine_and_fair_hole on the faces of `mesh` around the hole):
/// appends the patch's new vertices to `mesh.vertices` and returns its triangles. Falls back to
/// TriangulatePolyline when the neighbourhood is not a manifold CGAL can fair.
std::vector<Eigen::Vector3i> RefineAndFairHole(TriangleMesh& mesh, const std::vector<int>& loop);

}  // namespace semap
