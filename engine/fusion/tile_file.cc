#include "fusion/tile_file.h"

#include <bit>
#include <cstring>
#include <fstream>

#include "core/error.h"
#include "io/atomic_file.h"

namespace semap {
namespace {

constexpr char kMagic[8] = {'S', 'E', 'M', 'A', 'P', 'T', 'S', 'D'};
constexpr uint32_t kVersion = 1;

#pragma pack(push, 1)
struct Header {
  char magic[8];
  uint32_t version;
  double voxel_m;
  int32_t block_side, label_classes, tile_blocks, tile_x, tile_z;
  uint64_t blocks;
};
#pragma pack(pop)

int FloorDiv(int a, int b) { return a / b - (a % b != 0 && (a < 0) != (b < 0)); }

size_t BlockBytes(int label_classes) {
  return 3 * sizeof(int32_t) + sizeof(Voxel) * kBlockVoxels +
         sizeof(uint16_t) * kBlockVoxels * label_classes;
}

}  // namespace

TileId TileOf(const BlockKey& block, int tile_blocks) {
  return {FloorDiv(block.x(), tile_blocks), FloorDiv(block.z(), tile_blocks)};
}

void WriteTileFile(const std::filesystem::path& path, TileId id, int tile_blocks,
                   const TsdfVolume& volume) {
  static_assert(std::endian::native == std::endian::little, "tile files are little-endian");
  const TsdfOptions& o = volume.options();
  WriteFileAtomically(path, [&](std::ostream& out) {
    Header h;
    std::memcpy(h.magic, kMagic, sizeof(kMagic));
    h.version = kVersion;
    h.voxel_m = o.voxel_m;
    h.block_side = kBlockSide;
    h.label_classes = o.label_classes;
    h.tile_blocks = tile_blocks;
    h.tile_x = id.x;
    h.tile_z = id.z;
    h.blocks = volume.num_blocks();
    out.write(reinterpret_cast<const char*>(&h), sizeof(h));
    for (const BlockKey& key : volume.Keys()) {
      const VoxelBlock& block = *volume.Find(key);
      out.write(reinterpret_cast<const char*>(key.data()), 3 * sizeof(int32_t));
      out.write(reinterpret_cast<const char*>(block.voxels.data()), sizeof(block.voxels));
      out.write(reinterpret_cast<const char*>(block.label_scores.data()),
                sizeof(uint16_t) * block.label_scores.size());
    }
  });
}

void ReadTileFile(const std::filesystem::path& path, TileId id, int tile_blocks, TsdfVolume* volume,
                  const std::function<bool(const BlockKey&)>& keep) {
  const std::string bytes = ReadFileBytes(path);
  Header h;
  if (bytes.size() < sizeof(h) || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) {
    throw Error(path, "not a Semap TSDF tile file");
  }
  std::memcpy(&h, bytes.data(), sizeof(h));
  const TsdfOptions& o = volume->options();
  if (h.version != kVersion) {
    throw Error(path, "TSDF tile file version " + std::to_string(h.version) +
                          ", this Semap reads version " + std::to_string(kVersion));
  }
  if (h.voxel_m != o.voxel_m || h.block_side != kBlockSide || h.label_classes != o.label_classes ||
      h.tile_blocks != tile_blocks) {
    throw Error(path, "tile written with voxel " + std::to_string(h.voxel_m) + " m, " +
                          std::to_string(h.label_classes) + " label classes, " +
                          std::to_string(h.tile_blocks) + " blocks per tile; expected " +
                          std::to_string(o.voxel_m) + " m, " + std::to_string(o.label_classes) +
                          ", " + std::to_string(tile_blocks));
  }
  if (h.tile_x != id.x || h.tile_z != id.z) throw Error(path, "holds another tile");
  const size_t block_bytes = BlockBytes(h.label_classes);
  if (h.blocks > (bytes.size() - sizeof(h)) / block_bytes ||
      bytes.size() != sizeof(h) + h.blocks * block_bytes) {
    throw Error(path, "truncated or oversized TSDF tile file (" + std::to_string(h.blocks) +
                          " blocks declared, " + std::to_string(bytes.size()) + " bytes)");
  }
  const char* p = bytes.data() + sizeof(h);
  for (uint64_t b = 0; b < h.blocks; ++b, p += block_bytes) {
    BlockKey key;
    std::memcpy(key.data(), p, 3 * sizeof(int32_t));
    if (TileOf(key, tile_blocks) != id) throw Error(path, "holds a block outside its tile");
    if (keep && !keep(key)) continue;
    auto block = volume->NewBlock();
    std::memcpy(block->voxels.data(), p + 3 * sizeof(int32_t), sizeof(block->voxels));
    std::memcpy(block->label_scores.data(), p + 3 * sizeof(int32_t) + sizeof(block->voxels),
                sizeof(uint16_t) * block->label_scores.size());
    volume->Insert(key, std::move(block));
  }
}

}  // namespace semap
