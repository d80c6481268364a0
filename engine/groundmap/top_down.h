#pragma once
// The ground map judged from above (issue 26): the synthetic world's labels seen straight down
// over the map's cells (per cell centre, the class of the highest surface above it, found by
// rasterising the world mesh's faces onto the x-z grid), and the map scored against them over
// the cells the map observed. Cells whose top surface is tree canopy, a pole or a sign are left
// out: the ground beneath is what the map should show there, and the world cannot say what that
// is from above.

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/label_set.h"
#include "core/mesh.h"
#include "groundmap/ground_map.h"

namespace semap {

/// Per tile of a map solution, per cell: the label of the highest world face over the cell's
/// centre, or kNone where no face covers it.
struct TopDownTruth {
  static constexpr std::uint8_t kNone = 255;
  int tile_cells = 512;
  double cell_m = 0.1;
  std::map<TileKey, std::vector<std::uint8_t>> tiles;
  std::uint8_t Label(std::int64_t cx, std::int64_t cz) const;
};

/// The world's labels from above over the tiles of `solution` (its grid). Faces without a label
/// and vertical faces (no area from above) are skipped. Throws semap::Error when `world` has no
/// face labels.
TopDownTruth RenderTopDown(const TriangleMesh& world, const GroundMapSolution& solution);

struct TopDownOptions {
  /// Top classes left out (canopy, poles, signs): their cells are not scored.
  std::vector<std::string> excluded = {"tree", "post-pole", "street-signage", "shop-sign"};
  /// Vehicle cells over these true classes are "shadows": the flat-world vote's streaks.
  std::string vehicle = "vehicle";
  std::vector<std::string> open_ground = {"road", "pavement", "misc-vegetation"};
};

/// The map (after its CRF, and its unary) against the truth over the cells both have, excluding
/// options.excluded: {"scored_cells", "excluded_cells", "accuracy", "accuracy_before_crf",
/// "vehicle_cells_mapped", "vehicle_cells_true", "vehicle_iou", "shadow_share" (vehicle cells
/// over open ground / scored cells), "recall" {class: ...}, "iou" {class: ...}, "confusion" (the
/// ConfusionMatrix JSON after the CRF)}; with `path` (the cameras' centres) also "bands": the
/// scored cells right by their horizontal distance to the nearest camera (eval/mesh_metrics.h
/// ShareByBand: {"min_m", "max_m", "count", "share_pct"}).
nlohmann::json EvaluateTopDown(const GroundMapSolution& solution, const TopDownTruth& truth,
                               const LabelSet& labels, const TopDownOptions& options = {},
                               const std::vector<Eigen::Vector3d>& path = {});

}  // namespace semap
