#pragma once
// The scene edit list (docs/scene-editing.md): move, rotate, delete, duplicate and insert
// objects of a labelled scene, by instance id, in the scene's world frame. One format for the
// synthetic street (synth/scene_edit.h, recorded in synth.json) and the reconstructed one
// (semantic3d/mesh_scene_edit.h):
//
//   {"format": "semap-scene-edits", "version": 1, "edits": [
//     {"op": "move", "instance": 17, "translate": [1.5, 0, -3.0], "rotate_deg": 90},
//     {"op": "delete", "instance": 22},
//     {"op": "duplicate", "instance": 17, "translate": [0, 0, 6.0]},
//     {"op": "insert", "model": "sedan", "color": [40, 60, 160], "position": [3.0, 0, 25.0],
//      "yaw_deg": 0}]}

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace semap {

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

/// A turn about the vertical (-y, up: the scenes' y points down) by `degrees`, positive to the
/// left (counter-clockwise seen from above): the turn of a scene edit.
Eigen::Matrix3d SceneEditYaw(double degrees);

}  // namespace semap
