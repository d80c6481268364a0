#pragma once
// The current frame's LiDAR scan in the 3D view: a KITTI velodyne scan placed in the world by
// the frame's pose and the "Tr" calibration, each point coloured by the class of the octree
// leaf it falls in (when an octree is loaded and labels it) or else by its height.

#include <Eigen/Core>
#include <optional>
#include <span>
#include <vector>

#include "core/label_set.h"
#include "core/pose.h"

namespace semap {
class SemanticOctree;
}  // namespace semap

namespace semap::ui {

class SceneModel;

struct ScanPoints {
  std::vector<Eigen::Vector3f> points;  ///< world frame
  std::vector<Rgb> colors;              ///< one per point
  int by_class = 0;                     ///< points coloured by an octree class
};

/// Heights above the scan's 2nd percentile spread over this many metres of the turbo ramp.
inline constexpr double kScanHeightRangeM = 4.0;

/// `scan` (x, y, z, reflectance in the velodyne frame) placed by `world_from_velo`. Coloured by
/// the class of the occupied `octree` leaf a point falls in, with `palette` (LabelPalette), or
/// by its height above the scan's ground (turbo over kScanHeightRangeM; the world's up is -y).
ScanPoints PlaceScan(std::span<const Eigen::Vector4f> scan, const Pose& world_from_velo,
                     const SemanticOctree* octree, const std::vector<Rgb>& palette);

/// Frame `frame`'s scan, when the model's dataset has one for it, the velodyne calibration and
/// a pose for the frame; nullopt otherwise. Throws semap::Error naming a scan file that exists
/// but cannot be read.
std::optional<ScanPoints> FrameScan(const SceneModel& model, int frame,
                                    const SemanticOctree* octree);

}  // namespace semap::ui
