#pragma once
// Scene edits of a synthetic street: move, rotate, delete and duplicate its instances, insert
// vehicles from a small model library. The edit list is part of the sequence's options
// (synth.json, SynthOptions::edits), so the same JSON gives the identical edited sequence, with
// exact ground truth rendered after the edit.
//
// The edit list's format is io/scene_edits.h's.
//
// Rules:
//  - `instance` is the id of gt_instances and world/instances.json; ids never change, a
//    duplicate or an insert takes one above the largest id in use, in edit order;
//  - coordinates are in the world frame (x right, y down, z forward); a rotation turns about
//    the vertical through the instance's centre (its bounding box's, on the ground), positive
//    to the left (counter-clockwise seen from above); an inserted vehicle with yaw 0 faces +z;
//  - a moved, duplicated or inserted vehicle snaps to the ground under its centre (the highest
//    ground face there: road, kerb, pavement, verge), whatever the translation's y;
//  - only vehicles are edited unless SceneEditOptions::any_class (then an instance of the
//    static model is split off it first, and keeps the translation's y); a moving vehicle can
//    only be deleted;
//  - an edited object overlapping another one (their footprints intersect by more than
//    1 dm^2 at a common height) is a warning naming both, an error with `strict`.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "io/scene_edits.h"
#include "synth/world.h"

namespace semap::synth {

/// The vehicles an insert can take: "sedan", "hatchback", "suv", "van".
const std::vector<std::string>& VehicleModelNames();

struct SceneEditOptions {
  bool any_class = false;  ///< edit instances of any class, not only vehicles
  bool strict = false;     ///< an overlap is an error, not a warning
};

struct SceneEditReport {
  std::vector<std::string> warnings;  ///< the overlaps, naming both ids
  /// Per edit, the id a duplicate or an insert got (0 for the other ops).
  std::vector<uint32_t> new_instances;
};

/// The world-space bounding box of an instance that stands still.
struct InstanceBox {
  uint32_t id = 0;
  Eigen::Vector3d lo, hi;
};
/// Those of every instance of the static model and every placed object, ascending id (moving
/// vehicles have none: they move).
std::vector<InstanceBox> InstanceBoxes(const World& world);

/// Applies `edits` to `world` in order. Throws semap::Error naming the edit's index ("edit 1:
/// unknown instance 99"): an unknown or deleted instance, an unknown model, a non-vehicle
/// without any_class, a moving vehicle moved, no ground under a vehicle, an overlap with
/// strict. `world` is then partly edited: apply to a copy to keep the original.
SceneEditReport ApplySceneEdits(World& world, const semap::SceneEdits& edits,
                                const SceneEditOptions& options);

}  // namespace semap::synth
