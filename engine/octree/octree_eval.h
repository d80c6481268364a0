#pragma once
// Scores of a semantic octree against ground truth: occupancy against the world mesh, labels by
// projecting occupied leaves into ground-truth label images.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "core/camera.h"
#include "core/mesh.h"
#include "core/pose.h"
#include "octree/semantic_octree.h"

namespace semap {

struct OccupancyAccuracy {
  std::int64_t occupied = 0;             ///< occupied leaves at the finest level
  double occupied_near_surface_pct = 0;  ///< whose centre is within one leaf of the mesh
  std::int64_t free = 0;                 ///< free leaves at the finest level evaluated
  double free_off_surface_pct = 0;       ///< whose centre is over half a leaf from the mesh
  /// The occupied leaves near the surface by horizontal distance to the nearest camera (eval/
  /// mesh_metrics.h ShareByBand), when the cameras were given; null otherwise.
  nlohmann::json occupied_bands;
  nlohmann::json ToJson() const;
};

/// Every occupied leaf and up to `max_free` free leaves at the finest level (evenly spread);
/// with `path` (the cameras' centres) also the occupied leaves by distance from it.
OccupancyAccuracy EvaluateOccupancy(const SemanticOctree& octree, const TriangleMesh& world,
                                    std::int64_t max_free = 200000,
                                    const std::vector<Eigen::Vector3d>& path = {});

/// Label accuracy of the occupied labelled leaves seen in ground-truth views: a leaf is seen at
/// a pixel when its centre projects there and lies within one leaf of the ground-truth depth.
class LabelAccuracy {
 public:
  explicit LabelAccuracy(int num_classes) : confusion_(num_classes * num_classes, 0) {}
  /// `labels` CV_8UC1 class ids (others ignored), `depth` CV_32FC1 metres, of `camera` at
  /// `world_from_cam`.
  void AddView(const SemanticOctree& octree, const cv::Mat& labels, const cv::Mat& depth,
               const PinholeCamera& camera, const Pose& world_from_cam);
  std::int64_t samples() const;
  double accuracy_pct() const;
  nlohmann::json ToJson() const;

 private:
  std::vector<std::int64_t> confusion_;  ///< [truth * K + predicted]
};

}  // namespace semap
