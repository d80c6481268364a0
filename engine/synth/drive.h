#pragma once
// The camera's drive: a generated road course (straight runs, curves, junctions) or one that
// follows given poses, plus the centrelines of the roads that cross it.

#include <cstdint>
#include <vector>

#include "core/pose.h"
#include "synth/street.h"

namespace semap::synth {

struct DriveLayout {
  double lane_width_m = 3.5;           ///< the road centre is half a lane to the camera's left
  double junction_spacing_m = 200;     ///< mean distance between junctions along the drive
  double crossing_half_length_m = 90;  ///< crossing roads extend this far on each side
  double lookahead_m = 160;            ///< world built beyond the last frame
  double lookbehind_m = 40;            ///< world built behind the first frame
};

struct Drive {
  /// Camera centres (y = camera height, y down) from lookbehind_m before the first frame to
  /// lookahead_m after the last.
  Polyline camera_path;
  /// Pose of the left camera of each frame (camera frame: x right, y down, z forward).
  std::vector<Pose> world_from_cam;
  /// Centre lines of the driven road (index 0, half a lane left of camera_path) and of the
  /// roads crossing it at junctions.
  std::vector<Polyline> street_centrelines;
  /// Arc length on camera_path of frame 0 and of the last frame.
  double first_frame_s = 0, last_frame_s = 0;
};

/// A procedural course: frame i is i * frame_spacing_m along it, frame 0 at the origin looking
/// along +z (identity pose). Starts with a straight run with a junction 28-40 m ahead, then
/// alternates curves (radius 30-90 m) and straight runs; deterministic from `seed`.
Drive GenerateDrive(int frames, double frame_spacing_m, uint64_t seed, const DriveLayout& layout);

/// The drive of the first `frames` of `world_from_cam` (all poses are used for the look-ahead;
/// beyond the last pose the course continues straight). Junctions are added on straight parts.
Drive DriveAlongPoses(const std::vector<Pose>& world_from_cam, int frames, uint64_t seed,
                      const DriveLayout& layout);

}  // namespace semap::synth
