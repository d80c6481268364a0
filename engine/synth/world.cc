#include "synth/world.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.h"
#include "core/label_set.h"
#include "synth/objects.h"
#include "synth/placement.h"

namespace semap::synth {
namespace {

void Require(bool ok, const std::string& what) {
  if (!ok) throw Error("synthetic world options: " + what);
}

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

void WorldOptions::Check() const {
  Require(camera_height_m > 0.3 && camera_height_m < 5,
          "camera_height_m must be in (0.3, 5) m, got " + Num(camera_height_m));
  Require(lane_width_m >= 2 && lane_width_m <= 6,
          "lane_width_m must be in [2, 6] m, got " + Num(lane_width_m));
  Require(parking_width_m >= 1.9 && parking_width_m <= 4,
          "parking_width_m must be in [1.9, 4] m (a car is up to 1.9 m wide), got " +
              Num(parking_width_m));
  Require(pavement_width_m >= 1 && pavement_width_m <= 10,
          "pavement_width_m must be in [1, 10] m, got " + Num(pavement_width_m));
  Require(kerb_height_m >= 0 && kerb_height_m <= 0.4,
          "kerb_height_m must be in [0, 0.4] m, got " + Num(kerb_height_m));
  Require(ground_cell_m > 0.05 && ground_cell_m <= 2,
          "ground_cell_m must be in (0.05, 2] m, got " + Num(ground_cell_m));
  const double pavement_end = lane_width_m + parking_width_m + pavement_width_m;
  Require(corridor_m >= pavement_end + 15 && corridor_m <= 200,
          "corridor_m must be in [" + Num(pavement_end + 15) +
              ", 200] m (pavement end + 15 m for buildings), got " + Num(corridor_m));
  Require(junction_spacing_m >= 60,
          "junction_spacing_m must be >= 60 m, got " + Num(junction_spacing_m));
  Require(min_building_height_m >= 3 && min_building_height_m <= max_building_height_m &&
              max_building_height_m <= 200,
          "building heights must satisfy 3 <= min_building_height_m <= max_building_height_m "
          "<= 200, got " +
              Num(min_building_height_m) + " and " + Num(max_building_height_m));
  Require(parked_car_density >= 0 && parked_car_density <= 1,
          "parked_car_density must be in [0, 1], got " + Num(parked_car_density));
  Require(tree_density >= 0 && tree_density <= 1,
          "tree_density must be in [0, 1], got " + Num(tree_density));
  Require(pedestrians_per_100m >= 0 && pedestrians_per_100m <= 100,
          "pedestrians_per_100m must be in [0, 100], got " + Num(pedestrians_per_100m));
  Require(lamp_spacing_m >= 5, "lamp_spacing_m must be >= 5 m, got " + Num(lamp_spacing_m));
  Require(moving_vehicle_spacing_m >= 10,
          "moving_vehicle_spacing_m must be >= 10 m, got " + Num(moving_vehicle_spacing_m));
}

DriveLayout WorldOptions::Layout() const {
  DriveLayout layout;
  layout.lane_width_m = lane_width_m;
  layout.junction_spacing_m = junction_spacing_m;
  layout.crossing_half_length_m = corridor_m + 40;
  return layout;
}

ZoneLimits WorldOptions::Limits() const {
  ZoneLimits limits;
  limits.road_m = lane_width_m + parking_width_m;
  limits.pavement_m = limits.road_m + pavement_width_m;
  limits.corridor_m = corridor_m;
  return limits;
}

Pose MovingVehicle::WorldFromVehicle(double time_s) const {
  const double s = std::clamp(start_s_m + speed_mps * time_s, 0.0, lane.length());
  const Vec3 position = lane.PointAt(s);
  const Vec3 ahead = lane.PointAt(std::min(s + 1.5, lane.length()));
  const Vec3 behind = lane.PointAt(std::max(s - 1.5, 0.0));
  const Vec3 forward = (ahead - behind).normalized();
  const Vec3 down = (Vec3::UnitY() - forward.y() * forward).normalized();
  Pose pose = Pose::Identity();
  pose.linear().col(0) = down.cross(forward);
  pose.linear().col(1) = down;
  pose.linear().col(2) = forward;
  pose.translation() = position;
  return pose;
}

World BuildWorld(const WorldOptions& options, const Drive& drive) {
  options.Check();
  const ClassIds ids = ClassIds::FromLabelSet(LabelSet::Load("road13"));
  const StreetNetwork streets(drive.street_centrelines);
  const ZoneLimits limits = options.Limits();
  const GroundHeight ground(drive.camera_path, options.camera_height_m, options.corridor_m + 10);
  const ZoneField zones(streets, limits, options.ground_cell_m);

  World world;
  world.sky_label = ids.sky;
  world.world_from_cam = drive.world_from_cam;
  ModelBuilder builder(&world.static_model);
  Rng rng(HashCombine(options.seed, 0x3011D));

  Surface asphalt;
  asphalt.material = Material::kAsphalt;
  asphalt.color = {0.3f, 0.3f, 0.31f};
  asphalt.seed = static_cast<uint32_t>(rng.Bits());
  Surface kerb;
  kerb.material = Material::kKerb;
  kerb.color = {0.6f, 0.6f, 0.58f};
  Surface grass;
  grass.material = Material::kGrass;
  grass.color = {0.24f, 0.38f, 0.14f};
  grass.seed = static_cast<uint32_t>(rng.Bits());
  GroundStyle style;
  style.road_label = ids.road;
  style.pavement_label = ids.pavement;
  style.verge_label = ids.misc_vegetation;
  style.kerb_height_m = options.kerb_height_m;
  style.asphalt_surface = builder.AddSurface(asphalt);
  style.kerb_surface = builder.AddSurface(kerb);
  style.grass_surface = builder.AddSurface(grass);
  style.paving.material = Material::kPaving;
  style.paving.color = {0.62f, 0.6f, 0.57f};
  style.paving.cell_u = 0.6f;
  style.paving.cell_v = 0.4f;
  zones.AppendGround(ground, style, &builder);

  const PlacementContext context{streets, zones, ground, options, ids};
  AddLaneMarkings(context, &builder);
  PlaceObjects(context, rng, &builder, &world.instances);
  if (options.moving_vehicles) {
    world.moving_vehicles = PlaceMovingVehicles(context, rng, &world.instances);
  }
  if (world.instances.size() > 65535) {
    throw Error("synthetic world: " + std::to_string(world.instances.size()) +
                " object instances do not fit 16-bit instance images; use fewer frames or "
                "lower densities");
  }
  return world;
}

}  // namespace semap::synth
