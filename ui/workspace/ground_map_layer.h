#pragma once
// The ground map stage's output as the viewer shows it: the map read by its format's owner
// (groundmap/groundmap_file.h), its colours with unobserved cells transparent, draped at the
// height of the road under the trajectory, and the cells for picking.

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/label_set.h"
#include "core/pose.h"
#include "groundmap/groundmap_file.h"
#include "io/image_io.h"

namespace semap::ui {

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

class GroundMapLayer {
 public:
  static constexpr int kUnobserved = GroundMapSolution::kUnobserved;
  /// Rasters up to this many cells are drawn at full resolution (map.png), larger ones through
  /// overview.png: a 4096 x 4096 RGBA texture is 64 MB.
  static constexpr std::int64_t kMaxTextureCells = 4096LL * 4096;
  /// The map is drawn this far below the estimated ground (metres; y points down) so that a
  /// mesh's road, where both exist, is drawn over it instead of flickering with it: the demo's
  /// fused road lies within 4 cm of the estimate (99 % of its vertices near frame 40).
  static constexpr double kBelowGroundM = 0.10;

  /// ReadGroundMap(`dir`), the ground draped under `world_from_cam`. Throws semap::Error as
  /// ReadGroundMap does.
  static GroundMapLayer Load(const std::filesystem::path& dir,
                             const std::vector<Pose>& world_from_cam);

  const std::filesystem::path& dir() const { return map_.dir; }
  /// The map's label set: class names, and the void colour that marks unobserved cells.
  const LabelSet& labels() const { return map_.labels; }
  /// BGRA, unobserved cells transparent; map.png, or overview.png for very large maps.
  const cv::Mat& colors() const { return colors_; }
  const MapGeoreference& color_grid() const { return map_.color_grid; }
  /// BGRA on the same grid: a synthetic world's labels seen from above (top_down_truth.png,
  /// groundmap/groundmap_file.h), unobserved cells transparent; empty when the stage wrote none
  /// or the map is drawn from its overview.
  const cv::Mat& truth_colors() const { return truth_colors_; }
  /// The grid of the class ids picked (GroundMapFile::cells).
  const MapGeoreference& cell_grid() const { return map_.cells; }
  const GroundHeight& ground() const { return ground_; }
  double camera_height_m() const { return map_.camera_height_m; }
  bool has_confidence() const { return !map_.confidence.empty(); }

  /// The cell at world (x, z); nullopt outside the map.
  std::optional<MapCell> CellAt(double x, double z) const { return map_.CellAt(x, z); }

 private:
  GroundMapFile map_;
  cv::Mat colors_, truth_colors_;
  GroundHeight ground_{{}, 1.65};
};

/// "map cell (col, row) at x, z: class road, confidence 0.93".
std::string DescribeMapCell(const MapCell& cell, const LabelSet& labels);

}  // namespace semap::ui
