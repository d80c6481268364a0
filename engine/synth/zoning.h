#pragma once
// The ground of the synthetic world: a smooth elevation following the drive, and the zoning
// (road, kerb, pavement, verge) from a distance field to the street centrelines on a sparse
// grid that covers only a corridor around the streets.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "synth/model.h"
#include "synth/street.h"

namespace semap::synth {

/// World y (down) of the road surface: the height of the nearest point of the drive plus the
/// camera's height above the road, on a 2 m lattice smoothed by a binomial filter (sigma ~3 m)
/// and interpolated bilinearly. Exact under the camera on straight and evenly sloped roads;
/// smooth where passes of the drive at different heights meet. Immutable; thread-safe.
class GroundHeight {
 public:
  /// `camera_path` y is the camera height; the lattice covers its bounding box plus margin_m.
  GroundHeight(const Polyline& camera_path, double camera_height_m, double margin_m);
  /// Road surface y (down) at horizontal point `xz` (clamped to the lattice).
  double RoadY(const Eigen::Vector2d& xz) const;

 private:
  Eigen::Vector2d origin_{0, 0};
  int nx_ = 0, nz_ = 0;
  std::vector<double> y_;
};

enum class Zone : uint8_t { kRoad, kPavement, kVerge, kOutside };

/// Distances from the nearest street centreline (metres) at which the zones end.
struct ZoneLimits {
  double road_m = 5.7;      ///< road (lanes and parking strips) ends at the kerb face
  double kerb_top_m = 0.2;  ///< width of the kerb stone on top of the pavement
  double pavement_m = 8.7;  ///< pavement ends, verge and building lots begin
  double corridor_m = 50;   ///< nothing is built beyond
};

/// How the ground is labelled and textured.
struct GroundStyle {
  uint8_t road_label = 0, pavement_label = 0, verge_label = 0;
  double kerb_height_m = 0.12;
  uint32_t asphalt_surface = 0, kerb_surface = 0, grass_surface = 0;
  Surface paving;  ///< template; its u axis is turned along the nearest street per block
};

/// The zoning distance field on a sparse grid of 32 x 32-cell blocks. Immutable after
/// construction; keeps a reference to `streets`.
class ZoneField {
 public:
  ZoneField(const StreetNetwork& streets, const ZoneLimits& limits, double cell_m);

  const ZoneLimits& limits() const { return limits_; }
  /// Distance to the nearest centreline, linearly interpolated in the grid triangles; beyond
  /// the corridor (or outside the grid) at least limits().corridor_m.
  double DistanceAt(const Eigen::Vector2d& xz) const;
  Zone ZoneAt(const Eigen::Vector2d& xz) const;
  size_t num_blocks() const { return blocks_.size(); }

  /// Appends the ground mesh: grid triangles clipped along the iso-lines of the distance field
  /// at the zone limits (no staircase kerbs), with a vertical kerb face between road and
  /// pavement; pavement and verge are raised by style.kerb_height_m. Instance 0.
  void AppendGround(const GroundHeight& ground, const GroundStyle& style,
                    ModelBuilder* builder) const;

 private:
  struct Block {
    int64_t bi = 0, bj = 0;
    std::vector<float> distance;  ///< (kBlockCells + 1)^2 vertex values, row-major in j
  };
  float VertexDistance(int64_t gi, int64_t gj) const;
  void AppendBlock(const Block& block, const GroundHeight& ground, const GroundStyle& style,
                   uint32_t paving_surface, ModelBuilder* builder) const;

  const StreetNetwork& streets_;
  ZoneLimits limits_;
  double cell_m_;
  std::vector<Block> blocks_;
  std::unordered_map<int64_t, int> block_index_;
};

}  // namespace semap::synth
