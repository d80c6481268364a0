#pragma once
// The ground map stage's files (PROJECT/groundmap/, docs/file-formats.md "Ground map"), written
// and read back here, the one owner of the format:
//   map.json        georeference and metadata ({"format": "semap-groundmap", "version": 1})
//   map.png         palette colours, full resolution, with map.pgw (ESRI world file)
//   map_labels.png  uint8 class ids, 255 = never observed
//   map_unary.png   the vote alone, before the CRF (palette colours)
//   confidence.png  uint8, 255 x the vote share of the chosen label
//   overview.png    palette colours, at most overview_max_side pixels on its longer side
//   top_down_truth.png  a synthetic world's labels seen from above, on map.png's grid
//   summary.json    the stage's summary (the mean fitted camera height)
//
// Georeference: map.json's origin_xz_m (the top-left pixel's north-west corner) and cell_m;
// columns run along +x, rows along -z of the poses' world frame. map.pgw, when present, must
// agree with it; a disagreement is refused naming the files.

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/label_set.h"
#include "groundmap/ground_map.h"
#include "groundmap/top_down.h"

namespace semap {

/// File names of the pictures above, for readers of the folder (the report).
namespace groundmap_files {
inline constexpr char kMapImage[] = "map.png";
inline constexpr char kTopDownTruth[] = "top_down_truth.png";
}  // namespace groundmap_files

/// Pixel grid of a map raster on the world's x-z plane.
struct MapGeoreference {
  double origin_x = 0;  ///< world x of the west edge of column 0
  double origin_z = 0;  ///< world z of the north edge of row 0
  double pixel_m = 0.1;
  int width = 0, height = 0;  ///< pixels

  /// World (x, z) of the centre of pixel (col, row).
  Eigen::Vector2d PixelCentre(int col, int row) const;
  /// The pixel containing world (x, z); nullopt outside the raster.
  std::optional<Eigen::Vector2i> PixelAt(double x, double z) const;
  /// The same grid coarser by `factor` (overview.png: each pixel `factor` x `factor` cells).
  MapGeoreference Coarsened(int factor) const;
};

/// The grid an ESRI world file describes for an image of `width` x `height`; throws
/// semap::Error naming `path` when it is not six numbers of an unrotated, square-pixel,
/// north-up grid.
MapGeoreference ReadWorldFile(const std::filesystem::path& path, int width, int height);

/// Writes the map's files into `out_dir` (see the top of this file); full-resolution images are
/// skipped beyond `max_image_cells`. `metadata` is merged into map.json. Returns the written
/// file names.
std::vector<std::string> WriteGroundMap(const GroundMapSolution& solution, const LabelSet& labels,
                                        const nlohmann::json& metadata,
                                        std::int64_t max_image_cells, int overview_max_side,
                                        const std::filesystem::path& out_dir);

/// top_down_truth.png: `truth` (RenderTopDown of this `solution`) in palette colours over the cells
/// the map observed, on map.png's grid (the same georeference), so that the two can be compared
/// side by side. Returns the file name written.
std::string WriteTopDownTruth(const GroundMapSolution& solution, const TopDownTruth& truth,
                              const LabelSet& labels, const std::filesystem::path& out_dir);

/// A map cell under a query point.
struct MapCell {
  Eigen::Vector2i pixel;      ///< column, row in GroundMapFile::cells
  Eigen::Vector2d centre_xz;  ///< world x, z of the cell's centre
  int label = GroundMapSolution::kUnobserved;
  std::optional<double> confidence;  ///< 0..1, when confidence.png exists
};

/// A ground map read back.
struct GroundMapFile {
  std::filesystem::path dir;
  /// map.json's label set (road13 when it names none).
  LabelSet labels;
  /// The camera height the map stage projected with: summary.json's mean fitted height when it
  /// fitted planes, else map.json's options, else the stage's default 1.65 m.
  double camera_height_m = 1.65;
  /// The grid of cell_labels and confidence: map.json's cells, or the overview's when the
  /// full-resolution images were not written.
  MapGeoreference cells;
  cv::Mat cell_labels;  ///< CV_8UC1 class ids, GroundMapSolution::kUnobserved = never observed
  cv::Mat confidence;   ///< CV_8UC1, empty without confidence.png
  /// Palette colours (BGR): map.png at the cells' grid, or overview.png at its own.
  MapGeoreference color_grid;
  cv::Mat colors;

  /// The cell at world (x, z); nullopt outside the map.
  std::optional<MapCell> CellAt(double x, double z) const;
};

/// Reads `dir`/map.json and the images beside it. The colours come from map.png when the map
/// was written at full resolution and has at most `max_color_cells` cells, else from
/// overview.png. Throws semap::Error naming a missing or malformed file, a map of another
/// format or version, images whose size does not match map.json, a world file that disagrees
/// with it.
GroundMapFile ReadGroundMap(const std::filesystem::path& dir,
                            std::int64_t max_color_cells = INT64_MAX);

}  // namespace semap
