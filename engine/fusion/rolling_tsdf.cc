#include "fusion/rolling_tsdf.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <unordered_map>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/ply.h"
#include "io/project.h"

namespace semap {
namespace {

namespace fs = std::filesystem;

double MsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

int Mod(int a, int n) { return ((a % n) + n) % n; }

}  // namespace

int FusionOptions::tile_blocks() const {
  return std::max(1, static_cast<int>(std::lround(tile_m / tsdf.block_m())));
}

void FusionOptions::Check() const {
  tsdf.Check();
  if (!(tile_m >= 4 * tsdf.block_m())) throw Error("fusion options: tiles must be >= 4 blocks");
  if (!(tile_blocks() * tsdf.block_m() >= tsdf.max_depth_m)) {
    throw Error("fusion options: tile size " + std::to_string(tile_m) +
                " m is below the maximum depth " + std::to_string(tsdf.max_depth_m) + " m");
  }
  if (tile_blocks() * kBlockSide > (1 << 19)) throw Error("fusion options: tiles are too large");
  if (!(max_jump_m > 0)) throw Error("fusion options: maximum jump must be > 0 m");
}

RollingTsdf::RollingTsdf(FusionOptions options, fs::path dir)
    : options_(std::move(options)), dir_(std::move(dir)), active_(options_.tsdf) {
  options_.Check();
  EnsureWritableDir(dir_);
  std::error_code ec;
  fs::remove_all(dir_ / project_files::kTiles, ec);
  fs::remove(dir_ / project_files::kMesh, ec);
  EnsureWritableDir(dir_ / project_files::kTiles);
}

void RollingTsdf::AddTiles(const std::vector<fs::path>& tile_dirs) {
  SEMAP_CHECK(!centre_ && on_disk_.empty()) << "tiles are added before anything is fused";
  std::map<TileId, std::vector<fs::path>> parts;
  for (const fs::path& dir : tile_dirs) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw Error(dir, "is not a folder of fusion tiles");
    for (const auto& entry : fs::directory_iterator(dir)) {
      const std::string name = entry.path().filename().string();
      TileId id;
      char tail = 0;
      if (!name.ends_with(".tsdf") ||
          std::sscanf(name.c_str(), "tile_%d_%d.tsd%c", &id.x, &id.z, &tail) != 3) {
        continue;  // a tile's mesh, or an interrupted write's temporary file
      }
      parts[id].push_back(entry.path());
    }
  }
  for (const auto& [id, files] : parts) {
    TsdfVolume tile(options_.tsdf);
    for (const fs::path& file : files) {
      TsdfVolume part(options_.tsdf);
      ReadTileFile(file, id, options_.tile_blocks(), &part);
      tile.Add(part);
    }
    WriteTileFile(TilePath(id, ".tsdf"), id, options_.tile_blocks(), tile);
    on_disk_.insert(id);
  }
}

fs::path RollingTsdf::TilePath(TileId id, const std::string& extension) const {
  return dir_ / project_files::kTiles / (id.Name() + extension);
}

FrameOutcome RollingTsdf::Integrate(const cv::Mat& depth_m, const cv::Mat& color,
                                    const PinholeCamera& camera, const Pose& world_from_cam,
                                    const cv::Mat& sigma_m) {
  const auto start = std::chrono::steady_clock::now();
  FrameOutcome outcome;
  ++frames_since_fused_;
  if (!world_from_cam.matrix().allFinite()) {
    outcome.problem = "pose is not finite";
    return outcome;
  }
  const Vec3 position = world_from_cam.translation();
  if (last_position_) {
    const double jump = (position - *last_position_).norm();
    if (jump > options_.max_jump_m * frames_since_fused_) {
      outcome.problem =
          "camera jumps " + std::to_string(std::lround(jump)) + " m from the last fused frame";
      return outcome;
    }
  }
  last_position_ = position;
  frames_since_fused_ = 0;
  const int tile_blocks = options_.tile_blocks();
  const TileId centre = TileOf(
      (position / options_.tsdf.block_m()).array().floor().cast<int>().matrix(), tile_blocks);
  if (centre != centre_) MoveTo(centre);
  outcome.stats = active_.Integrate(
      depth_m, color, camera, world_from_cam,
      [&](const BlockKey& b) {
        const TileId t = TileOf(b, tile_blocks);
        return std::abs(t.x - centre.x) <= 1 && std::abs(t.z - centre.z) <= 1;
      },
      sigma_m);
  outcome.fused = outcome.stats.valid_pixels > 0;
  if (!outcome.fused) outcome.problem = "no valid depth (NaN, inf, zero or beyond range)";
  totals_.peak_blocks = std::max(totals_.peak_blocks, active_.num_blocks());
  outcome.ms = MsSince(start);
  return outcome;
}

void RollingTsdf::MoveTo(TileId centre) {
  centre_ = centre;
  const std::set<TileId> loaded = loaded_;
  for (const TileId& t : loaded) {
    if (std::abs(t.x - centre.x) > 1 || std::abs(t.z - centre.z) > 1) RollOut(t, true);
  }
  for (int dz = -1; dz <= 1; ++dz) {
    for (int dx = -1; dx <= 1; ++dx) {
      const TileId t{centre.x + dx, centre.z + dz};
      if (!loaded_.insert(t).second || !on_disk_.count(t)) continue;
      ReadTileFile(TilePath(t, ".tsdf"), t, options_.tile_blocks(), &active_);
      ++totals_.tile_reloads;
    }
  }
}

void RollingTsdf::RollOut(TileId id, bool mesh) {
  const int tile_blocks = options_.tile_blocks();
  loaded_.erase(id);
  const TsdfVolume tile =
      active_.Take([&](const BlockKey& b) { return TileOf(b, tile_blocks) == id; });
  if (tile.num_blocks() == 0) return;
  WriteTileFile(TilePath(id, ".tsdf"), id, tile_blocks, tile);
  on_disk_.insert(id);
  ++totals_.tile_writes;
  if (mesh) WritePly(TilePath(id, ".ply"), MeshTile(id, tile).mesh);
}

ExtractedMesh RollingTsdf::MeshTile(TileId id, const TsdfVolume& tile) const {
  // Cells on the tile's +x / +z border reach into the first voxels of those neighbours.
  const int tile_blocks = options_.tile_blocks();
  TsdfVolume border(options_.tsdf);
  for (const auto& [dx, dz] : {std::pair{1, 0}, {0, 1}, {1, 1}}) {
    const TileId n{id.x + dx, id.z + dz};
    if (loaded_.count(n) || !on_disk_.count(n)) continue;  // in memory, or nothing there
    ReadTileFile(TilePath(n, ".tsdf"), n, tile_blocks, &border, [&](const BlockKey& b) {
      return (dx == 0 || Mod(b.x(), tile_blocks) == 0) && (dz == 0 || Mod(b.z(), tile_blocks) == 0);
    });
  }
  const BlockSource source({&tile, &active_, &border});
  return ExtractMesh(source, tile.Keys(), options_.tsdf.voxel_m, options_.mesh);
}

bool RollingTsdf::IsSeam(const EdgeKey& edge) const {
  const int n = options_.tile_blocks() * kBlockSide;
  return ((edge.dir & 1) == 0 && Mod(edge.voxel.x(), n) == 0) ||
         ((edge.dir & 4) == 0 && Mod(edge.voxel.z(), n) == 0);
}

FusionTotals RollingTsdf::Finish(Progress& progress) {
  const auto start = std::chrono::steady_clock::now();
  const std::set<TileId> loaded = loaded_;
  for (const TileId& t : loaded) RollOut(t, false);
  centre_.reset();
  progress.BeginStage("mesh", static_cast<int64_t>(on_disk_.size()));
  PlyMeshStream merged(dir_ / project_files::kMesh);
  std::unordered_map<EdgeKey, int, EdgeKeyHash> seam;  // vertices two tiles share
  for (const TileId& id : on_disk_) {
    TsdfVolume tile(options_.tsdf);
    ReadTileFile(TilePath(id, ".tsdf"), id, options_.tile_blocks(), &tile);
    const ExtractedMesh m = MeshTile(id, tile);
    WritePly(TilePath(id, ".ply"), m.mesh);
    std::vector<int> index(m.mesh.num_vertices());
    for (size_t v = 0; v < index.size(); ++v) {
      const bool shared = IsSeam(m.vertex_edges[v]);
      if (shared) {
        const auto it = seam.find(m.vertex_edges[v]);
        if (it != seam.end()) {
          index[v] = it->second;
          continue;
        }
      }
      index[v] = merged.AddVertex(m.mesh.vertices[v], m.mesh.vertex_colors[v]);
      if (shared) seam.emplace(m.vertex_edges[v], index[v]);
    }
    for (const Eigen::Vector3i& f : m.mesh.faces) {
      merged.AddFace({index[f[0]], index[f[1]], index[f[2]]});
    }
    totals_.outputs.push_back("tiles/" + id.Name() + ".tsdf");
    totals_.outputs.push_back("tiles/" + id.Name() + ".ply");
    progress.Advance();
  }
  merged.Commit();
  progress.EndStage();
  totals_.outputs.push_back(project_files::kMesh);
  totals_.vertices = merged.num_vertices();
  totals_.faces = merged.num_faces();
  totals_.tiles = static_cast<int>(on_disk_.size());
  totals_.mesh_seconds = MsSince(start) / 1000;
  return totals_;
}

}  // namespace semap
