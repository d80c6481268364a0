#pragma once
// A 3D view's camera as plain numbers, and the small JSON camera file of `semap render
// --camera FILE` (docs/viewer.md):
//   {"format": "semap-camera", "version": 1, "position": [x, y, z],
//    "focal_point": [x, y, z], "view_up": [x, y, z], "view_angle_deg": 40,
//    "parallel_scale_m": 30}      (optional: orthographic, half the view's height in metres)
// Coordinates are in the world frame of the project (KITTI: y points down).

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/camera.h"
#include "core/pose.h"

namespace semap::ui {

struct ViewCamera {
  Vec3 position{0, -10, -20};
  Vec3 focal_point{0, 0, 0};
  Vec3 view_up{0, -1, 0};
  double view_angle_deg = 40;   ///< vertical field of view
  double parallel_scale_m = 0;  ///< > 0: orthographic, half the view's height; 0: perspective

  /// Throws semap::Error naming `source` when the camera cannot render (coincident position
  /// and focal point, view_up parallel to the viewing direction, angle outside (0, 180), a
  /// negative parallel scale).
  void Check(const std::string& source) const;
};

ViewCamera ReadViewCamera(const std::filesystem::path& path);
/// Written atomically.
void WriteViewCamera(const std::filesystem::path& path, const ViewCamera& camera);
std::string ViewCameraToJson(const ViewCamera& camera);
ViewCamera ViewCameraFromJson(const std::string& text, const std::string& source);

/// Behind and above the camera of `world_from_cam`, looking along its heading: the view that
/// follows the vehicle. Distances in metres.
ViewCamera ChaseCamera(const Pose& world_from_cam, double behind_m = 12, double above_m = 6);
/// Exactly the camera of `world_from_cam` with the vertical field of view of `intrinsics`.
ViewCamera FirstPersonCamera(const Pose& world_from_cam, const PinholeCamera& intrinsics);

/// The pinhole camera (square pixels, principal point at the centre) and world_from_cam pose
/// (x right, y down, z forward) that see what perspective `camera` shows in a viewport of
/// `width` x `height` pixels; the inverse of FirstPersonCamera. Throws semap::Error for an
/// orthographic camera or an empty viewport.
std::pair<PinholeCamera, Pose> PinholeOfView(const ViewCamera& camera, int width, int height);

/// Straight down (+y, KITTI's down) onto world (x, z) on the ground at `ground_y`,
/// orthographic, north (+z) up and east (+x) to the right as in the map images, showing
/// `half_height_m` above and below the centre.
ViewCamera TopDownCamera(double x, double z, double ground_y, double half_height_m);

/// The world's up: KITTI's y points down.
inline Vec3 WorldUp() { return {0, -1, 0}; }

/// The turntable: `camera` turned about the vertical through its focal point by
/// `azimuth_deg` and tilted by `elevation_deg` (positive: looking down more), with the view's
/// up kept on the world's `up`, so the street never tips edge-on. The elevation stops 5 degrees
/// short of straight up and straight down; the distance to the focal point is kept.
ViewCamera Turntable(const ViewCamera& camera, double azimuth_deg, double elevation_deg,
                     const Vec3& up = WorldUp());

/// First-person look: `camera` turned about its own position (the eye) by `azimuth_deg` about
/// the vertical and `elevation_deg` (positive: looking up more), with the view's up kept on the
/// world's `up`. The same 5-degree stops as Turntable; the focal distance is kept.
ViewCamera LookAround(const ViewCamera& camera, double azimuth_deg, double elevation_deg,
                      const Vec3& up = WorldUp());

/// Flying: `camera` moved `forward_m` along its viewing direction, `right_m` to its right and
/// `up_m` along the world's `up`, the focal point with it (the view direction is kept).
ViewCamera Fly(const ViewCamera& camera, double forward_m, double right_m, double up_m,
               const Vec3& up = WorldUp());
/// A fly step in metres: a tenth of the distance to the focal point, within [0.2, 20] m, so that
/// a step is small near the street and large over the whole map.
double FlyStep(const ViewCamera& camera);

/// Frames a flythrough visits: every `step`-th frame of a trajectory of `num_frames`.
std::vector<int> CameraPathFrames(int num_frames, int step);

}  // namespace semap::ui
