#pragma once
// Tiles of the rolling grid on disk: PROJECT/fusion/tiles/tile_<x>_<z>.tsdf, a self-identifying
// versioned binary file of a tile's voxel blocks (docs/file-formats.md), little-endian:
//
//   char[8] "SEMAPTSD", uint32 version (1), float64 voxel_m, int32 block_side (8),
//   int32 label_classes, int32 tile_blocks, int32 tile_x, int32 tile_z, uint64 blocks,
//   then per block: int32 bx, by, bz; 512 x {float32 tsdf, float32 weight, uint8 r, g, b, pad};
//   512 * label_classes uint16 scores.

#include <compare>
#include <filesystem>
#include <functional>
#include <string>

#include "fusion/tsdf_volume.h"

namespace semap {

/// A square column of the world, `tile_blocks` blocks wide in x and z, unbounded in y.
struct TileId {
  int x = 0, z = 0;
  auto operator<=>(const TileId&) const = default;
  std::string Name() const { return "tile_" + std::to_string(x) + "_" + std::to_string(z); }
};

/// The tile holding a block.
TileId TileOf(const BlockKey& block, int tile_blocks);

/// Writes the blocks of `volume` as tile `id`, atomically. Throws semap::Error naming the file.
void WriteTileFile(const std::filesystem::path& path, TileId id, int tile_blocks,
                   const TsdfVolume& volume);

/// Adds the blocks of a tile file for which `keep` (when given) returns true to `volume`.
/// Throws semap::Error naming the file when it is not a tile file, has another version, was
/// written with another voxel size, label classes, tile size or tile, or is truncated.
void ReadTileFile(const std::filesystem::path& path, TileId id, int tile_blocks, TsdfVolume* volume,
                  const std::function<bool(const BlockKey&)>& keep = {});

}  // namespace semap
