#pragma once
// The zero level set of a TSDF as a welded, coloured triangle mesh, by marching tetrahedra (the
// method; six tetrahedra per cell, the same split in every cell) or marching cubes (faces of a
// cell with four crossings are resolved by the mean of their corners, the same in both cells
// that share the face). Either way the surface is watertight where the field is observed.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/mesh.h"
#include "fusion/tsdf_volume.h"

namespace semap {

enum class MeshMethod { kTetrahedra, kCubes };

/// A vertex lies on the edge from `voxel` to voxel + (dir & 1, dir >> 1 & 1, dir >> 2 & 1).
struct EdgeKey {
  Eigen::Vector3i voxel;
  uint8_t dir = 0;
  bool operator==(const EdgeKey& o) const { return voxel == o.voxel && dir == o.dir; }
};

struct EdgeKeyHash {
  size_t operator()(const EdgeKey& k) const {
    return (static_cast<size_t>(PackBlockKey(k.voxel)) * 0x9E3779B97F4A7C15ull) ^ k.dir;
  }
};

struct ExtractedMesh {
  TriangleMesh mesh;                  ///< welded, vertex colours, outward = free space
  std::vector<EdgeKey> vertex_edges;  ///< the edge each vertex lies on
};

/// Meshes the cells (cubes of 8 neighbouring voxels) whose lowest voxel lies in one of
/// `blocks`; the cells' other corners are looked up in `source`, so the meshes of adjacent sets
/// of blocks (tiles) meet without cracks on their common border, sharing the border vertices
/// (same edge keys, bit-identical positions). Cells with an unobserved corner, or with corners
/// at both +1 and -1 (no distance information: occlusion edges), are skipped. Parallel.
ExtractedMesh ExtractMesh(const BlockSource& source, const std::vector<BlockKey>& blocks,
                          double voxel_m, MeshMethod method);

}  // namespace semap
