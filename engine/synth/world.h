#pragma once
// The procedural street world: ground (road, kerbs, pavements, verges), lane markings,
// buildings, vehicles, pedestrians, trees, poles, signs, bollards, hedges, walls. Every face has a
// road13 class and an instance id; moving vehicles are kept apart with a pose per time.
// World frame: KITTI camera convention (x right, y down, z forward), the camera of frame 0 of a
// generated drive at the origin; elevation is -y.

#include <cstdint>
#include <string>
#include <vector>

#include "core/pose.h"
#include "synth/drive.h"
#include "synth/model.h"
#include "synth/street.h"
#include "synth/zoning.h"

namespace semap::synth {

/// Layout and density of the world. Distances in metres.
struct WorldOptions {
  uint64_t seed = 1;              ///< same seed and options give the identical world
  double camera_height_m = 1.65;  ///< camera above the road surface
  double lane_width_m = 3.5;      ///< two lanes; the camera drives in the right one
  double parking_width_m = 2.2;   ///< parking strip between each lane and its kerb
  double pavement_width_m = 3.0;  ///< raised pavement behind the kerb
  double kerb_height_m = 0.12;
  double corridor_m = 50;           ///< the world extends this far from every street centre line
  double ground_cell_m = 0.5;       ///< zoning grid cell, in (0.05, 2]
  double junction_spacing_m = 200;  ///< mean distance between junctions along the drive
  double min_building_height_m = 6, max_building_height_m = 25;
  double parked_car_density = 0.65;      ///< share of parking places taken, in [0, 1]
  double pedestrians_per_100m = 6;       ///< per side of each street, >= 0
  double tree_density = 0.7;             ///< share of tree places planted, in [0, 1]
  double lamp_spacing_m = 32;            ///< street lamps along each side, > 0
  bool moving_vehicles = false;          ///< traffic in the opposite lane
  double moving_vehicle_spacing_m = 70;  ///< mean gap between moving vehicles, > 0

  /// Throws semap::Error explaining the first unusable option.
  void Check() const;
  DriveLayout Layout() const;
  ZoneLimits Limits() const;
};

struct InstanceInfo {
  uint32_t id = 0;    ///< > 0; 0 is "no instance" (road, sky, ...)
  uint8_t label = 0;  ///< road13 class id
  std::string kind;   ///< e.g. "building", "parked_car", "moving_car", "tree", "sign_plate"
};

/// A vehicle driving along a lane at constant speed, stopping at the lane's end.
struct MovingVehicle {
  uint32_t instance = 0;
  Model model;           ///< in the vehicle frame: origin on the road, x right, y down, z forward
  Polyline lane;         ///< lane centre in the direction of travel, y = road surface
  double start_s_m = 0;  ///< arc length along `lane` at time 0
  double speed_mps = 0;

  /// Pose of the vehicle at `time_s` seconds, pitched with the road.
  Pose WorldFromVehicle(double time_s) const;
};

/// An object standing still, kept apart from the static model with a pose of its own, so that a
/// scene edit (synth/scene_edit.h) can move, delete or duplicate it: the parked vehicles, and
/// any instance an edit takes out of the static model.
struct PlacedObject {
  uint32_t instance = 0;
  Model model;  ///< in its own frame (the world frame for an object split off the static model)
  Pose world_from_object = Pose::Identity();
};

struct World {
  Model static_model;                 ///< everything that does not move but the placed objects
  std::vector<PlacedObject> objects;  ///< ascending instance id
  std::vector<MovingVehicle> moving_vehicles;
  std::vector<InstanceInfo> instances;  ///< instances[i].id == i + 1
  std::vector<Pose> world_from_cam;     ///< left camera of each frame
  uint8_t sky_label = 0;                ///< class of pixels where nothing is hit
  std::vector<uint32_t> deleted;        ///< instances a scene edit removed (ids stay taken)

  /// Everything that stands still, in the world frame: the static model and the placed objects
  /// at their poses (face labels and instances kept).
  TriangleMesh SceneMesh() const;
};

/// Moves the faces of the instances `ids` out of the static model into PlacedObjects (their
/// frame the world's, so that they render exactly as before), kept in id order among
/// `world.objects`. Throws semap::Error naming an id the static model has no face of.
void SplitOffInstances(World& world, const std::vector<uint32_t>& ids);

/// Builds the world around `drive`. Throws semap::Error on bad options (WorldOptions::Check)
/// or when the world needs more than 65535 instances (the 16-bit instance images).
World BuildWorld(const WorldOptions& options, const Drive& drive);

}  // namespace semap::synth
