#include "octree/octree_eval.h"

#include <Eigen/Geometry>
#include <cmath>

#include "eval/mesh_metrics.h"

namespace semap {

nlohmann::json OccupancyAccuracy::ToJson() const {
  nlohmann::json j = {{"occupied_leaves", occupied},
                      {"occupied_near_surface_pct", occupied_near_surface_pct},
                      {"free_leaves", free},
                      {"free_off_surface_pct", free_off_surface_pct}};
  if (!occupied_bands.is_null()) j["occupied_bands"] = occupied_bands;
  return j;
}

OccupancyAccuracy EvaluateOccupancy(const SemanticOctree& octree, const TriangleMesh& world,
                                    std::int64_t max_free,
                                    const std::vector<Eigen::Vector3d>& path) {
  const double leaf = octree.options().resolution_m;
  std::int64_t free_total = 0;
  Eigen::AlignedBox3d region;
  octree.ForEachLeaf([&](const OctreeLeaf& l) {
    if (!l.max_depth) return true;
    region.extend(l.centre);
    free_total += !l.occupied;
    return true;
  });
  OccupancyAccuracy result;
  if (region.isEmpty()) return result;
  region.min().array() -= 2 * leaf;
  region.max().array() += 2 * leaf;
  const MeshDistance distance(world, 2 * leaf, region);
  const std::int64_t free_step =
      std::max<std::int64_t>(1, free_total / std::max<std::int64_t>(1, max_free));
  std::int64_t near = 0, off = 0, free_index = 0;
  std::vector<Eigen::Vector3f> occupied_centres;  // for the bands
  std::vector<std::uint8_t> occupied_near;
  octree.ForEachLeaf([&](const OctreeLeaf& l) {
    if (!l.max_depth) return true;
    if (l.occupied) {
      ++result.occupied;
      const bool is_near = distance.Distance(l.centre) <= leaf;
      near += is_near;
      if (!path.empty()) {
        occupied_centres.push_back(l.centre.cast<float>());
        occupied_near.push_back(is_near ? 1 : 0);
      }
    } else if (free_index++ % free_step == 0) {
      ++result.free;
      off += distance.Distance(l.centre) > 0.5 * leaf;
    }
    return true;
  });
  result.occupied_near_surface_pct = result.occupied > 0 ? 100.0 * near / result.occupied : 0;
  result.free_off_surface_pct = result.free > 0 ? 100.0 * off / result.free : 0;
  if (!path.empty()) {
    result.occupied_bands =
        ShareByBand(DistanceToPath(occupied_centres, path, kMeshBandEdgesM.back()), occupied_near);
  }
  return result;
}

void LabelAccuracy::AddView(const SemanticOctree& octree, const cv::Mat& labels,
                            const cv::Mat& depth, const PinholeCamera& camera,
                            const Pose& world_from_cam) {
  const int k = octree.num_classes();
  const double leaf = octree.options().resolution_m;
  const Pose cam_from_world = world_from_cam.inverse();
  octree.ForEachLeaf([&](const OctreeLeaf& l) {
    if (l.label < 0) return true;
    const Eigen::Vector3d p = cam_from_world * l.centre;
    if (p.z() < 0.1) return true;
    const Eigen::Vector2d px = camera.Project(p);
    const int u = static_cast<int>(std::lround(px.x())), v = static_cast<int>(std::lround(px.y()));
    if (u < 0 || v < 0 || u >= labels.cols || v >= labels.rows) return true;
    const float d = depth.at<float>(v, u);
    const int truth = labels.at<std::uint8_t>(v, u);
    if (d <= 0 || std::abs(d - p.z()) > leaf || truth >= k) return true;
    ++confusion_[static_cast<std::size_t>(truth) * k + l.label];
    return true;
  });
}

std::int64_t LabelAccuracy::samples() const {
  std::int64_t total = 0;
  for (auto c : confusion_) total += c;
  return total;
}

double LabelAccuracy::accuracy_pct() const {
  const int k = static_cast<int>(std::lround(std::sqrt(confusion_.size())));
  std::int64_t correct = 0;
  for (int i = 0; i < k; ++i) correct += confusion_[static_cast<std::size_t>(i) * k + i];
  const std::int64_t total = samples();
  return total > 0 ? 100.0 * static_cast<double>(correct) / static_cast<double>(total) : 0;
}

nlohmann::json LabelAccuracy::ToJson() const {
  return {{"samples", samples()}, {"accuracy_pct", accuracy_pct()}};
}

}  // namespace semap
