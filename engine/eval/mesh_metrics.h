#pragma once
// Accuracy and completeness of a reconstructed mesh against a reference mesh (the synthetic
// world): accuracy = share of the estimate's vertices within a threshold of the reference;
// completeness = share of samples of the reference's visible surface within the threshold of
// the estimate.

#include <Eigen/Geometry>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>
#include <unordered_map>
#include <vector>

#include "core/camera.h"
#include "core/mesh.h"
#include "core/pose.h"

namespace semap {

/// Point-to-mesh distances up to a bound: a hashed uniform grid whose cells list the triangles
/// within `max_distance_m` of them. Immutable after construction; Distance is thread-safe.
class MeshDistance {
 public:
  /// Indexes the triangles of `mesh` that come within max_distance_m of `region`.
  MeshDistance(const TriangleMesh& mesh, double max_distance_m, const Eigen::AlignedBox3d& region);
  /// Distance from `p` to the nearest triangle, or +inf when none is within max_distance_m.
  double Distance(const Eigen::Vector3d& p) const;

 private:
  uint64_t CellOf(const Eigen::Vector3d& p) const;

  const TriangleMesh& mesh_;
  double max_distance_m_;
  double cell_m_;
  std::unordered_map<uint64_t, std::vector<uint32_t>> cells_;
};

/// Distance from `p` to the triangle (a, b, c).
double PointTriangleDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                             const Eigen::Vector3d& b, const Eigen::Vector3d& c);

/// Points of the surface seen in depth maps, at most one per cell of a grid, so that the
/// samples spread evenly over the surface however often it was seen.
class SurfaceSampler {
 public:
  explicit SurfaceSampler(double cell_m) : cell_m_(cell_m) {}
  /// Back-projects every `stride`-th pixel with depth in (0, max_depth_m] into the world.
  void Add(const cv::Mat& depth_m, const PinholeCamera& camera, const Pose& world_from_cam,
           double max_depth_m, int stride = 2);
  std::vector<Eigen::Vector3f> Points() const;

 private:
  double cell_m_;
  std::unordered_map<uint64_t, Eigen::Vector3f> points_;
};

/// Accuracy and completeness of the points at one range of distance from the path.
struct MeshAccuracyBand {
  double min_m = 0, max_m = 0;  ///< horizontal (x-z) distance to the nearest camera centre
  int64_t vertices = 0;
  double accuracy_pct = 0;
  int64_t surface_samples = 0;
  double completeness_pct = 0;
};

/// The bands' edges, metres: 0-4, 4-8, 8-12 (the fusion's default range), 12-16, 16-20, 20-30.
inline const std::vector<double> kMeshBandEdgesM = {0, 4, 8, 12, 16, 20, 30};

/// Horizontal (x-z) distance from each point to the nearest of `centres` (camera centres along
/// a path), through a grid of the centres; +inf beyond `max_m`. Parallel over points.
std::vector<float> DistanceToPath(const std::vector<Eigen::Vector3f>& points,
                                  const std::vector<Eigen::Vector3d>& centres, double max_m);

/// Per band of `distance` (kMeshBandEdgesM) the elements whose flag is 0 or 1 (others, e.g.
/// 255 for "not scored", are left out): [{"min_m", "max_m", "count", "share_pct"}], share_pct
/// the percentage flagged 1 (0 for an empty band).
nlohmann::json ShareByBand(const std::vector<float>& distance, const std::vector<uint8_t>& flags);

struct MeshAccuracy {
  double threshold_m = 0;
  int64_t vertices = 0;         ///< vertices of the estimate
  double accuracy_pct = 0;      ///< of those, within threshold_m of the reference
  int64_t surface_samples = 0;  ///< samples of the visible reference surface
  double completeness_pct = 0;  ///< of those, within threshold_m of the estimate
  /// By distance from the path (kMeshBandEdgesM), when camera centres were given; points
  /// farther than the last edge are in no band.
  std::vector<MeshAccuracyBand> bands;
  nlohmann::json ToJson() const;
};

/// Parallel over points. With `camera_centres` (the cameras that saw the surface) also the
/// figures by distance from the path.
MeshAccuracy EvaluateMesh(const TriangleMesh& estimate, const TriangleMesh& reference,
                          const std::vector<Eigen::Vector3f>& visible_surface, double threshold_m,
                          const std::vector<Eigen::Vector3d>& camera_centres = {});

}  // namespace semap
