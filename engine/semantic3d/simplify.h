#pragma once
// Label-preserving simplification of a labelled mesh (CGAL's Surface_mesh_simplification, edge
// collapse with Lindstrom-Turk cost and placement). Edges between faces of different labels,
// the mesh's border edges and the edges lying on a fusion tile's border (both ends within 1 mm
// of a plane x = k * tile_m or z = k * tile_m) are constrained: they are never collapsed and
// their vertices never move, and an edge whose two ends both touch a constrained edge is not
// collapsed either. So label boundaries, holes and tile seams keep their exact shape and every
// face keeps its label; only the insides of the labelled regions lose faces.

#include <cstddef>
#include <nlohmann/json.hpp>

#include "core/mesh.h"

namespace semap {

struct SimplifyOptions {
  double face_ratio = 0.5;  ///< stop when at most this share of the faces is left, (0, 1]
  double tile_m = 32;       ///< fusion tile side (fusion/rolling_tsdf.h); <= 0: no tile seams
  void Check() const;
};

struct SimplifySummary {
  size_t faces_before = 0, faces_after = 0;
  size_t degenerate_dropped = 0;  ///< zero-area faces left out before simplifying
  size_t constrained_edges = 0;
  double seconds = 0;
  nlohmann::json ToJson() const;
};

/// `mesh` (face_labels required; face_instances kept when present) simplified. Non-manifold
/// vertices are split first (CGAL's orient_polygon_soup), so any fused mesh is accepted.
/// Throws semap::Error for bad options or a mesh without face labels.
TriangleMesh SimplifyLabelledMesh(const TriangleMesh& mesh, const SimplifyOptions& options,
                                  SimplifySummary* summary = nullptr);

}  // namespace semap
