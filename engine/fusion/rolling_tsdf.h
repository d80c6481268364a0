#pragma once
// TSDF fusion of arbitrarily long drives in a rolling 3x3x1 grid of tiles (METHODS.md section
// 3): only the tiles around the vehicle's current tile (over the horizontal x-z plane of the
// world frame; KITTI: y down) stay in memory. A tile the vehicle leaves is written to
// <dir>/tiles/tile_<x>_<z>.tsdf and meshed (tile_<x>_<z>.ply); a tile it re-enters is read back
// and fused further. Finish() meshes every tile with its neighbours' border voxels, so tile
// meshes meet without cracks, and streams them into one welded <dir>/mesh.ply.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/progress.h"
#include "fusion/mesh_extraction.h"
#include "fusion/tile_file.h"
#include "fusion/tsdf_volume.h"

namespace semap {

struct FusionOptions {
  TsdfOptions tsdf;
  /// Side of the square tiles, metres, rounded to whole blocks; at least 4 blocks and at least
  /// the maximum depth, so that everything in range falls into the 3x3 grid.
  double tile_m = 32;
  MeshMethod mesh = MeshMethod::kTetrahedra;
  /// A frame whose camera moved farther than this per frame since the last fused frame is
  /// skipped with a warning (a pose glitch), metres, > 0.
  double max_jump_m = 5;

  int tile_blocks() const;
  /// Throws semap::Error explaining the first unusable option.
  void Check() const;
  nlohmann::json ToJson() const { return json::Write(*this); }
  static constexpr json::Names kMeshNames{std::to_array<json::Named<MeshMethod>>(
      {{MeshMethod::kTetrahedra, "tetrahedra"}, {MeshMethod::kCubes, "cubes"}})};
  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("tsdf", self.tsdf);
    v("tile_m", self.tile_m);
    v("mesh", self.mesh, kMeshNames);
    v("max_jump_m", self.max_jump_m);
  }
};

struct FrameOutcome {
  bool fused = false;   ///< the frame added depth to the volume
  std::string problem;  ///< why the frame was skipped or gave nothing; empty when fine
  IntegrationStats stats;
  double ms = 0;  ///< integration time (including tile roll-out/in)
};

struct FusionTotals {
  size_t vertices = 0, faces = 0;    ///< of the merged mesh
  int tiles = 0;                     ///< tiles on disk
  int tile_writes = 0;               ///< tiles written (rolled out), re-writes counted
  int tile_reloads = 0;              ///< tiles read back when the vehicle returned
  size_t peak_blocks = 0;            ///< most voxel blocks in memory at once
  double mesh_seconds = 0;           ///< final meshing of all tiles and the merged mesh
  std::vector<std::string> outputs;  ///< files written, relative to the output folder
};

class RollingTsdf {
 public:
  /// Starts afresh in `dir` (removing tiles and mesh of an earlier run there). Throws
  /// semap::Error on bad options or when `dir` cannot be written.
  RollingTsdf(FusionOptions options, std::filesystem::path dir);

  /// Fuses one depth map of `camera` at `world_from_cam` (see TsdfVolume::Integrate). Rolls
  /// tiles out and in as the camera changes tile. A pose that is not finite or jumps (see
  /// FusionOptions::max_jump_m) skips the frame: fused = false with the problem.
  FrameOutcome Integrate(const cv::Mat& depth_m, const cv::Mat& color, const PinholeCamera& camera,
                         const Pose& world_from_cam, const cv::Mat& sigma_m = {});
  /// The next frames are another drive's (an area's): no jump is measured from this one's.
  void StartDrive() { last_position_.reset(); }

  /// Adds the tiles of other runs' tile folders (<dir>/tiles of runs with the same options) to
  /// this one's, tile by tile (TsdfVolume::Add), before anything is integrated: the merge of a
  /// drive's segments. One tile is in memory at a time. Throws semap::Error naming a tile file
  /// of other options or a malformed one.
  void AddTiles(const std::vector<std::filesystem::path>& tile_dirs);

  /// Writes the tiles in memory, meshes every tile and writes the tile PLYs and the merged
  /// mesh. Reports stage "mesh" with one unit per tile. Call once, last.
  FusionTotals Finish(Progress& progress);

  const FusionOptions& options() const { return options_; }
  const TsdfVolume& active() const { return active_; }
  size_t peak_blocks() const { return totals_.peak_blocks; }
  std::filesystem::path TilePath(TileId id, const std::string& extension) const;

 private:
  void MoveTo(TileId centre);
  void RollOut(TileId id, bool mesh);
  ExtractedMesh MeshTile(TileId id, const TsdfVolume& tile) const;
  bool IsSeam(const EdgeKey& edge) const;

  FusionOptions options_;
  std::filesystem::path dir_;
  TsdfVolume active_;
  std::optional<TileId> centre_;
  std::set<TileId> loaded_;   ///< tiles in memory (the 3x3 grid around the centre)
  std::set<TileId> on_disk_;  ///< tiles with a tile file
  std::optional<Vec3> last_position_;
  int frames_since_fused_ = 0;
  FusionTotals totals_;
};

}  // namespace semap
