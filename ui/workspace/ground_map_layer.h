#pragma once
// The ground map stage's output (PROJECT/groundmap/, docs/file-formats.md "Ground map") as the
// viewer shows it: a colour raster with its georeference on the world's x-z plane, draped at
// the height of the road under the trajectory, and the class ids and confidences for picking.
//
// Georeference: map.json's origin_xz_m (the top-left pixel's north-west corner) and cell_m;
// columns run along +x, rows along -z. map.pgw, when present, must agree with it (it is the
// same grid written for GIS tools); a disagreement is refused naming the files.

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/label_set.h"
#include "core/pose.h"
#include "io/image_io.h"

namespace semap::ui {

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

/// Column/row ranges of a raster cut into tiles of at most `max_side` pixels.
struct MapTile {
  int col0 = 0, row0 = 0, cols = 0, rows = 0;
};
std::vector<MapTile> TileRaster(int width, int height, int max_side);

/// The world y of the ground under a trajectory: the point `camera_height_m` below each
/// camera (along its own down axis, as the map stage assumed when it projected the pixels).
/// GroundY(x, z) is that of the trajectory point nearest (x, z) in the x-z plane.
class GroundHeight {
 public:
  /// An empty trajectory: the world is the first camera's frame, the ground at y = height.
  GroundHeight(const std::vector<Pose>& world_from_cam, double camera_height_m);
  double GroundY(double x, double z) const;

 private:
  std::vector<Eigen::Vector3d> ground_;  ///< subsampled ground points under the cameras
  double default_y_ = 0;
};

/// A map cell under a pick.
struct MapCell {
  Eigen::Vector2i pixel;             ///< column, row in GroundMapLayer::cell_grid()
  Eigen::Vector2d centre_xz;         ///< world x, z of the cell's centre
  int label = 255;                   ///< class id, 255 = never observed
  std::optional<double> confidence;  ///< 0..1, when confidence.png exists
};

class GroundMapLayer {
 public:
  static constexpr int kUnobserved = 255;
  /// Rasters up to this many cells are drawn at full resolution (map.png), larger ones through
  /// overview.png: a 4096 x 4096 RGBA texture is 64 MB.
  static constexpr std::int64_t kMaxTextureCells = 4096LL * 4096;
  /// The map is drawn this far below the estimated ground (metres; y points down) so that a
  /// mesh's road, where both exist, is drawn over it instead of flickering with it: the demo's
  /// fused road lies within 4 cm of the estimate (99 % of its vertices near frame 40).
  static constexpr double kBelowGroundM = 0.10;

  /// Reads `dir`/map.json and the images beside it; the ground is draped under
  /// `world_from_cam`. Throws semap::Error naming a missing or malformed file, a map of another
  /// format or version, images whose size does not match map.json, a world file that disagrees
  /// with it.
  static GroundMapLayer Load(const std::filesystem::path& dir,
                             const std::vector<Pose>& world_from_cam);

  const std::filesystem::path& dir() const { return dir_; }
  /// map.json's label set (road13 when it names none): class names, and the void colour that
  /// marks unobserved cells, drawn transparent.
  const LabelSet& labels() const { return labels_; }
  /// BGRA, unobserved cells transparent; map.png, or overview.png for very large maps.
  const cv::Mat& colors() const { return colors_; }
  const MapGeoreference& color_grid() const { return color_grid_; }
  /// The grid of the class ids picked: map.json's cells (map_labels.png, confidence.png), or
  /// the overview's when the full-resolution images were not written.
  const MapGeoreference& cell_grid() const { return cell_grid_; }
  const GroundHeight& ground() const { return ground_; }
  double camera_height_m() const { return camera_height_m_; }
  bool has_confidence() const { return !confidence_.empty(); }

  /// The cell at world (x, z); nullopt outside the map. Class from map_labels.png (else the
  /// colour raster's palette colour), confidence from confidence.png when it exists.
  std::optional<MapCell> CellAt(double x, double z) const;

 private:
  std::filesystem::path dir_;
  LabelSet labels_;
  cv::Mat colors_, cell_labels_, confidence_;
  MapGeoreference color_grid_, cell_grid_;
  GroundHeight ground_{{}, 1.65};
  double camera_height_m_ = 1.65;
};

/// "map cell (col, row) at x, z: class road, confidence 0.93".
std::string DescribeMapCell(const MapCell& cell, const LabelSet& labels);

}  // namespace semap::ui
