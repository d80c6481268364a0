#pragma once
// The overhead semantic map of the ground (IROS 2012, METHODS section 5): a world-fixed grid of
// square cells on the map plane (world x, z), filled online by the labelled pixels of every
// frame and labelled by a Potts CRF.
//
// Votes (vote "depth", the default). A labelled pixel with a depth is a 3D point. Within
// ground_band_m of the frame's ground plane it votes at its own cell; above the band (up to
// footprint_max_height_m) it votes its class at the cell straight below it, the object's
// footprint, with weight footprint_weight; below the band it does not vote. An object's point
// (above the band, or of a class that is not flat) votes footprint_offset_m farther from the
// camera: the surface seen is the near edge of its footprint. A pixel without depth
// votes through the plane (as below) only when its class is one of flat_classes. Nothing votes
// beyond depth_far_m ahead, where stereo depth is too coarse for 10 cm cells. Ground seen under an
// object (below it in the image, behind it, within overhang_m of its footprint: the road between a
// car's wheels) does not vote, since from above that cell is the object. Objects then stand on
// their footprints instead of casting streaks behind them, and what an object hides gets no vote
// from that frame: the cells behind a parked car are decided by the frames that see them.
//
// Votes (vote "homography", the published flat-world vote, kept for comparison with the seed's
// figures). The registered pixel set T_i of cell i in a frame is the set of pixels whose centre's
// ray meets the frame's ground plane inside the cell (and inside the frontal patch). Each pixel
// is mapped to its cell through the plane (the inverse homography), so every ground pixel votes
// exactly once per frame, at a cost independent of the cell size; cells smaller than a pixel's
// footprint get no pixel from that frame (nearer frames fill them). Cell i keeps, per map label
// l, V_il = sum_t c_t delta(x_t = l) over all frames and the total weight W_i = sum_t c_t, so the
// unary of METHODS eq. (5) is psi_i(l) = -log((1 + V_il) / (|L| + W_i)). Sky and void pixels
// never vote; the map's labels are the label set's classes minus sky.
//
// Tiles. Cells are grouped into square tiles of tile_cells x tile_cells held in a hash map; a
// tile farther than keep_radius_m from the camera is written to the tile folder and dropped, and
// read back when the camera returns, so memory stays bounded on maps of any length.
//
// CRF. Potts gamma on the 4- or 8-connected grid of observed cells, minimised per tile by
// alpha-expansion over the tile plus a margin of crf_margin_cells taken from its neighbours; the
// margin's labels are discarded, so a tile's border cells see the same neighbourhood as interior
// ones and tile borders do not show.

#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/camera.h"
#include "core/label_set.h"
#include "core/progress.h"
#include "crf/alpha_expansion.h"
#include "groundmap/ground_plane.h"
#include "io/json_fields.h"

namespace semap {

struct GroundMapOptions {
  double cell_m = 0.1;  ///< cell side, metres, > 0
  /// The frontal patch of each frame, in its camera's frame: forward (camera z) from patch_near_m
  /// to patch_far_m, lateral (camera x) within +-patch_half_width_m.
  double patch_near_m = 0;
  double patch_far_m = 25;
  double patch_half_width_m = 12;
  /// c_t: 1 for every pixel (uniform, as published) or 1 / (1 + (d / weight_distance_m)^2) with
  /// d the distance of the pixel's ground point from the camera (distance).
  enum class Weighting { kUniform, kDistance };
  Weighting weighting = Weighting::kUniform;
  double weight_distance_m = 10;
  /// How a pixel finds its cell: its depth (see the top of this file) or the plane alone.
  enum class Vote { kDepth, kHomography };
  Vote vote = Vote::kDepth;
  double ground_band_m = 0.3;           ///< |height above the plane| counted as ground, > 0
  double footprint_weight = 1.0;        ///< weight of a point above the band, >= 0
  double footprint_max_height_m = 4.0;  ///< points higher above the plane do not vote
  /// The depth vote's range: no pixel votes whose ground point lies farther ahead, metres (a
  /// stereo depth's error grows with the square of the distance; the patch still applies).
  double depth_far_m = 12;
  /// An object's point (above the band, or of a class not in flat_classes) votes this far behind
  /// itself, horizontally along its viewing ray: a surface seen is the object's near boundary and
  /// its footprint lies behind it, metres, >= 0 (0: at the point, where on a 10 cm grid about
  /// half of a car's seen faces land in the cell before it).
  double footprint_offset_m = 0.2;
  /// A ground point seen below an object point in the image, farther away and within this
  /// distance of the object's footprint, lies under the object and does not vote, metres (0: off;
  /// the default, the depth vote's range, bounds nothing the vote reaches: a car's body 0.3 m up
  /// seen from 10 m behind shows the road 2.3 m under it).
  double overhang_m = 12.0;
  /// Classes a pixel without depth may vote through the plane (names of the label set).
  std::vector<std::string> flat_classes = {"road", "pavement", "misc-vegetation"};
  int tile_cells = 512;       ///< tile side in cells, >= 16 (512 x 10 cm = 51.2 m)
  double keep_radius_m = 40;  ///< tiles farther than this from the camera leave memory, > 0
  bool run_crf = true;
  double gamma = 1.0;         ///< Potts weight between 4-neighbours (diagonals: gamma / sqrt 2)
  int connectivity = 8;       ///< 4 or 8
  int crf_margin_cells = 32;  ///< overlap taken from neighbouring tiles, >= 0, < tile_cells
  crf::ExpansionOptions expansion;

  static constexpr json::Names kWeightingNames{std::to_array<json::Named<Weighting>>(
      {{Weighting::kUniform, "uniform"}, {Weighting::kDistance, "distance"}})};
  static constexpr json::Names kVoteNames{std::to_array<json::Named<Vote>>(
      {{Vote::kDepth, "depth"}, {Vote::kHomography, "homography"}})};

  /// Throws semap::Error explaining the first unusable option.
  void Check() const;
  nlohmann::json ToJson() const { return json::Write(*this); }
  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("cell_m", self.cell_m);
    v("patch_near_m", self.patch_near_m);
    v("patch_far_m", self.patch_far_m);
    v("patch_half_width_m", self.patch_half_width_m);
    v("weighting", self.weighting, kWeightingNames);
    v("weight_distance_m", self.weight_distance_m);
    v("vote", self.vote, kVoteNames);
    v("ground_band_m", self.ground_band_m);
    v("footprint_weight", self.footprint_weight);
    v("footprint_max_height_m", self.footprint_max_height_m);
    v("depth_far_m", self.depth_far_m);
    v("footprint_offset_m", self.footprint_offset_m);
    v("overhang_m", self.overhang_m);
    v("flat_classes", self.flat_classes);
    v("tile_cells", self.tile_cells);
    v("keep_radius_m", self.keep_radius_m);
    v("run_crf", self.run_crf);
    v("gamma", self.gamma);
    v("connectivity", self.connectivity);
    v("crf_margin_cells", self.crf_margin_cells);
    v("expansion", self.expansion);
  }
};

struct TileKey {
  int x = 0;
  int z = 0;
  auto operator<=>(const TileKey&) const = default;
};

/// Where cell (cx, cz) lives: its tile of `tile_cells` x `tile_cells` cells and its index in it
/// (x + tile_cells z).
struct CellInTile {
  TileKey key;
  std::size_t index = 0;
};
CellInTile FindCell(std::int64_t cx, std::int64_t cz, int tile_cells);

struct FrameVotes {
  std::int64_t pixels = 0;      ///< pixels that voted
  double weight = 0;            ///< their total weight
  std::int64_t footprints = 0;  ///< of them, points above the ground band (depth vote)
  std::int64_t flat = 0;        ///< of them, pixels without depth voting through the plane
};

/// The map's labels after Solve, per tile: label-set ids, 255 where no pixel was ever registered.
struct TileLabels {
  std::vector<std::uint8_t> crf;         ///< after the CRF (the unary argmin when it did not run)
  std::vector<std::uint8_t> unary;       ///< the vote's argmin alone
  std::vector<std::uint8_t> confidence;  ///< 255 (1 + V_il) / (|L| + W_i) of the CRF label
};

struct GroundMapSolution {
  double cell_m = 0.1;
  int tile_cells = 512;
  std::map<TileKey, TileLabels> tiles;
  double energy_before = 0;  ///< sum over tiles (tile + margin) of E at the unary argmin
  double energy_after = 0;   ///< and after alpha-expansion
  std::int64_t observed_cells = 0;
  double crf_seconds = 0;

  static constexpr std::uint8_t kUnobserved = 255;
  /// Label of cell (cx, cz) (covering world x in [cx, cx + 1) * cell_m, z likewise).
  std::uint8_t Label(std::int64_t cx, std::int64_t cz, bool after_crf = true) const;
};

struct GroundMapStats {
  int tiles = 0;           ///< tiles ever touched
  int resident_tiles = 0;  ///< in memory now
  int peak_resident_tiles = 0;
  int tiles_written = 0;
  int tiles_read = 0;
  double resident_mb = 0;
  double peak_resident_mb = 0;
};

class GroundMap {
 public:
  /// `tile_dir` receives evicted tiles (created when needed). Throws semap::Error for bad options.
  GroundMap(const LabelSet& labels, GroundMapOptions options, std::filesystem::path tile_dir);

  const GroundMapOptions& options() const { return options_; }
  /// Label-set id of each map label (the set's classes without sky).
  const std::vector<int>& map_classes() const { return map_classes_; }

  /// Adds the votes of one frame: `labels` (CV_8UC1 label-set ids, the camera's size) seen by
  /// `camera` at `world_from_cam` with the ground `plane` in that camera's frame, and for the
  /// depth vote its `depth` (CV_32FC1 metres along the camera's z, 0 or non-finite = none; the
  /// camera's size). Throws semap::Error for a size or type mismatch, a non-finite pose, an
  /// unusable plane, or a depth vote without depth.
  FrameVotes AddFrame(const cv::Mat& labels, const PinholeCamera& camera,
                      const Pose& world_from_cam, const GroundPlane& plane,
                      const cv::Mat& depth = cv::Mat());

  /// V_i0..V_i(M-1) then W_i of cell (cx, cz); zeros when never observed.
  std::vector<float> CellVotes(std::int64_t cx, std::int64_t cz);

  /// Labels every observed cell (CRF per tile with overlap when run_crf). Reports stage
  /// "groundmap crf" per tile; semap::Cancelled on cancel.
  GroundMapSolution Solve(Progress& progress = NullProgress());

  GroundMapStats stats() const;

  /// Writes every tile in memory to the tile folder, which then holds all of the map's votes
  /// (the ground map stage keeps it as an output, for merges).
  void WriteTiles();
  /// Adds the votes of the tiles in another map's tile folder (after its WriteTiles). Maps made
  /// with the same options and label set add up cell by cell: the votes of disjoint sets of
  /// frames give the map of all of them, exactly where the weights are whole numbers (uniform
  /// weighting, whole footprint weights), within float rounding otherwise. Throws semap::Error
  /// naming a tile of other options or a malformed one.
  void AddVotes(const std::filesystem::path& tile_dir);

 private:
  struct VoteTile {
    std::vector<float> data;  ///< cells x (M + 1), cell index x + tile_cells z
    bool dirty = false;
    std::uint64_t last_use = 0;
  };
  int stride() const { return static_cast<int>(map_classes_.size()) + 1; }
  std::filesystem::path TilePath(const TileKey& key) const;
  /// The tile, read back or created when `create`; nullptr for a never-touched tile otherwise.
  VoteTile* Fetch(const TileKey& key, bool create);
  void Evict(const TileKey& key);
  void WriteTile(const TileKey& key, const VoteTile& tile) const;
  VoteTile ReadTile(const std::filesystem::path& path, const TileKey& key) const;
  void NoteResidency();
  TileLabels SolveTile(const TileKey& key, double& energy_before, double& energy_after,
                       std::int64_t& observed);

  GroundMapOptions options_;
  std::filesystem::path tile_dir_;
  std::vector<int> map_classes_;
  std::vector<int> map_index_of_;   ///< label-set id (0..255) -> map label, -1 = never votes
  std::vector<std::uint8_t> flat_;  ///< label-set id (0..255) -> one of flat_classes
  std::unordered_map<std::int64_t, VoteTile> resident_;
  std::set<TileKey> known_;    ///< every tile ever touched
  std::set<TileKey> on_disk_;  ///< tiles whose current votes are in their file
  std::uint64_t clock_ = 0;
  int peak_resident_ = 0;
  int tiles_written_ = 0;
  int tiles_read_ = 0;
};

}  // namespace semap
