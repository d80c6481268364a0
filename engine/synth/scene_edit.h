#pragma once
// Scene edits of a synthetic street: move, rotate, delete and duplicate its instances, insert
// vehicles from a small model library. The edit list is part of the sequence's options
// (synth.json, SynthOptions::edits), so the same JSON gives the identical edited sequence, with
// exact ground truth rendered after the edit.
//
//   {"format": "semap-scene-edits", "version": 1, "edits": [
//     {"op": "move", "instance": 17, "translate": [1.5, 0, -3.0], "rotate_deg": 90},
//     {"op": "delete", "instance": 22},
//     {"op": "duplicate", "instance": 17, "translate": [0, 0, 6.0]},
//     {"op": "insert", "model": "sedan", "color": [40, 60, 160], "position": [3.0, 0, 25.0],
//      "yaw_deg": 0}]}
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
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "synth/world.h"

namespace semap::synth {

struct SceneEdit {
  enum class Op { kMove, kDelete, kDuplicate, kInsert };
  Op op = Op::kMove;
  uint32_t instance = 0;                                   ///< move, delete, duplicate
  Eigen::Vector3d translate = Eigen::Vector3d::Zero();     ///< move, duplicate: metres
  double rotate_deg = 0;                                   ///< move, duplicate
  std::string model;                                       ///< insert: VehicleModelNames()
  Eigen::Vector3d color = Eigen::Vector3d(150, 150, 150);  ///< insert: paint, RGB 0..255
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      ///< insert: ground centre
  double yaw_deg = 0;                                      ///< insert

  nlohmann::json ToJson() const;
  /// Throws semap::Error naming `where` for an unknown op or key, a missing or malformed field
  /// or a non-finite number.
  static SceneEdit FromJson(const nlohmann::json& j, const std::string& where);
};

/// The versioned edit list.
struct SceneEdits {
  std::vector<SceneEdit> edits;

  bool empty() const { return edits.empty(); }
  nlohmann::json ToJson() const;
  /// Throws semap::Error naming `where` and the edit's index ("edit 2: ...").
  static SceneEdits FromJson(const nlohmann::json& j, const std::string& where);
  /// Reads a file of the format above; throws semap::Error naming it.
  static SceneEdits Load(const std::filesystem::path& path);
};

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
SceneEditReport ApplySceneEdits(World& world, const SceneEdits& edits,
                                const SceneEditOptions& options);

}  // namespace semap::synth
