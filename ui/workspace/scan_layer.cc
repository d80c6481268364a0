#include "ui/workspace/scan_layer.h"

#include <algorithm>

#include "io/kitti.h"
#include "octree/semantic_octree.h"
#include "ui/workspace/mesh_coloring.h"
#include "ui/workspace/scene_model.h"

namespace semap::ui {

ScanPoints PlaceScan(std::span<const Eigen::Vector4f> scan, const Pose& world_from_velo,
                     const SemanticOctree* octree, const std::vector<Rgb>& palette) {
  ScanPoints out;
  out.points.reserve(scan.size());
  const Eigen::Isometry3f transform = world_from_velo.cast<float>();
  for (const Eigen::Vector4f& p : scan) {
    const Eigen::Vector3f world = transform * p.head<3>();
    if (world.allFinite()) out.points.push_back(world);
  }
  if (out.points.empty()) return out;
  // Heights (up is -y) above the scan's ground: its 2nd percentile, robust to a few points
  // below the road (reflections, kerbs).
  std::vector<float> heights(out.points.size());
  std::transform(out.points.begin(), out.points.end(), heights.begin(),
                 [](const Eigen::Vector3f& p) { return -p.y(); });
  std::vector<float> sorted = heights;
  const auto low = sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 50);
  std::nth_element(sorted.begin(), low, sorted.end());
  const float ground = *low;
  out.colors.resize(out.points.size());
  for (size_t i = 0; i < out.points.size(); ++i) {
    if (octree != nullptr) {
      const PointQuery q = octree->Query(out.points[i].cast<double>());
      if (q.state == SpaceState::kOccupied && q.label >= 0 &&
          q.label < static_cast<int>(palette.size())) {
        out.colors[i] = palette[q.label];
        ++out.by_class;
        continue;
      }
    }
    out.colors[i] = TurboColor((heights[i] - ground) / kScanHeightRangeM);
  }
  return out;
}

std::optional<ScanPoints> FrameScan(const SceneModel& model, int frame,
                                    const SemanticOctree* octree) {
  const auto& dataset = model.dataset();
  if (!dataset || !dataset->cam_from_velo() || frame < 0 || frame >= dataset->size() ||
      frame >= static_cast<int>(model.trajectory().size())) {
    return std::nullopt;
  }
  const auto& path = dataset->frames()[frame].velodyne;
  if (!path) return std::nullopt;
  const std::vector<Eigen::Vector4f> scan = ReadVelodyneScan(*path);
  return PlaceScan(scan, model.trajectory()[frame] * *dataset->cam_from_velo(), octree,
                   LabelPalette(model.labels()));
}

}  // namespace semap::ui
