#pragma once
// What a click in the 3D view hit: the 3D view's picker fills it, tools read it.

#include "core/pose.h"

namespace semap::ui {

struct ScenePick {
  enum class Kind { kNothing, kMeshFace, kCamera, kVoxel, kMapCell } kind = Kind::kNothing;
  Vec3 point = Vec3::Zero();  ///< world coordinates of the hit
  int face = -1;              ///< kMeshFace: face index
  int frame = -1;             ///< kCamera: frame of the frustum hit
  int voxel = -1;             ///< kVoxel: index into the workspace's VoxelSet
  // kMapCell: `point` lies on the ground map; GroundMapLayer::CellAt(x, z) says which cell.
};

}  // namespace semap::ui
