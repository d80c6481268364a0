#pragma once
// The octree layer of the 3D view: the semantic octree's leaves (PROJECT/octree/octree.sot)
// as coloured cubes. A level cut-off merges leaves into the cells of a coarser tree level, and
// level of detail coarsens further until at most `max_voxels` cubes remain, so that large
// trees stay fluid.

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace semap {
class SemanticOctree;
}

namespace semap::ui {

struct VoxelLayerOptions {
  bool show_free = false;      ///< free leaves too (drawn grey), not just occupied ones
  int max_level = 16;          ///< finest tree level shown, 1..16 (16: the leaves)
  size_t max_voxels = 300000;  ///< level of detail: coarser levels until at most this many
};

/// Cubes to draw, one entry per cell.
struct VoxelSet {
  std::vector<Eigen::Vector3f> centres;
  std::vector<float> sizes;       ///< side, metres
  std::vector<uint8_t> labels;    ///< majority class; 255 unlabelled or free
  std::vector<float> confidence;  ///< share of the class scores of the majority class, 0..1
  std::vector<uint8_t> free;      ///< 1 for free space
  int level = 16;                 ///< tree level of the cells drawn
};

/// Cells of `octree` at `options`. Throws semap::Error for a level outside 1..16.
VoxelSet CollectVoxels(const SemanticOctree& octree, const VoxelLayerOptions& options);

/// The cubes to draw while the camera moves: the occupied cells of `voxels` merged into
/// grid-aligned cells of twice, four times, ... their smallest side until at most `max_cubes`
/// remain (the cells of coarser tree levels, as the octree's cells are aligned to the grid). A
/// merged cell takes the class with the most volume and that class's mean confidence; free
/// space is left out. `voxels` unchanged (without free cells) when it is small enough.
VoxelSet CoarsenVoxels(const VoxelSet& voxels, size_t max_cubes);

/// The first cube the ray origin + t * direction (t > 0) enters, or -1: what a click on the
/// octree layer hits. Free cells count only with `include_free`. `t` (when given) receives the
/// distance along the ray in units of |direction|.
int FirstVoxelOnRay(const VoxelSet& voxels, const Eigen::Vector3d& origin,
                    const Eigen::Vector3d& direction, bool include_free, double* t = nullptr);

}  // namespace semap::ui
