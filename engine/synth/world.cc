#include "synth/world.h"

#include <algorithm>
#include <cmath>
#include <map>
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

TriangleMesh World::SceneMesh() const {
  TriangleMesh scene = static_model.mesh;
  for (const PlacedObject& object : objects) {
    TriangleMesh placed = object.model.mesh;
    for (Eigen::Vector3f& v : placed.vertices) {
      v = (object.world_from_object * v.cast<double>()).cast<float>();
    }
    scene.Append(placed);
  }
  return scene;
}

void SplitOffInstances(World& world, const std::vector<uint32_t>& ids) {
  std::map<uint32_t, size_t> index;  // instance -> position among the new objects
  std::vector<PlacedObject> split(ids.size());
  for (size_t k = 0; k < ids.size(); ++k) {
    index[ids[k]] = k;
    split[k].instance = ids[k];
  }
  const Model& from = world.static_model;
  Model kept;
  kept.surfaces = from.surfaces;
  // The model (k; ids.size(): the kept one) and new index of each vertex; a vertex used by two
  // models (the builder never shares one) would get a copy in the second, through `shared`.
  std::vector<int> vertex_model(from.mesh.num_vertices(), -1), vertex_index(vertex_model);
  std::map<std::pair<size_t, int>, int> shared;
  std::vector<std::map<uint32_t, uint32_t>> surface_map(ids.size());
  for (size_t f = 0; f < from.num_faces(); ++f) {
    const auto instance = index.find(from.mesh.face_instances[f]);
    const size_t k = instance == index.end() ? ids.size() : instance->second;
    Model& to = k == ids.size() ? kept : split[k].model;
    Eigen::Vector3i face;
    for (int c = 0; c < 3; ++c) {
      const int v = from.mesh.faces[f][c];
      const auto add = [&] {
        to.mesh.vertices.push_back(from.mesh.vertices[v]);
        return static_cast<int>(to.mesh.vertices.size()) - 1;
      };
      if (vertex_model[v] < 0) {
        vertex_model[v] = static_cast<int>(k);
        vertex_index[v] = add();
      }
      if (vertex_model[v] == static_cast<int>(k)) {
        face[c] = vertex_index[v];
      } else {
        auto [it, inserted] = shared.try_emplace({k, v}, 0);
        if (inserted) it->second = add();
        face[c] = it->second;
      }
    }
    to.mesh.faces.push_back(face);
    to.mesh.face_labels.push_back(from.mesh.face_labels[f]);
    to.mesh.face_instances.push_back(from.mesh.face_instances[f]);
    uint32_t surface = from.face_surfaces[f];
    if (k < ids.size()) {
      auto [s, inserted] =
          surface_map[k].try_emplace(surface, static_cast<uint32_t>(to.surfaces.size()));
      if (inserted) to.surfaces.push_back(from.surfaces[surface]);
      surface = s->second;
    }
    to.face_surfaces.push_back(surface);
  }
  for (const PlacedObject& object : split) {
    if (object.model.num_faces() == 0) {
      throw Error("synthetic world: instance " + std::to_string(object.instance) +
                  " has no face in the static model");
    }
  }
  world.static_model = std::move(kept);
  for (PlacedObject& object : split) world.objects.push_back(std::move(object));
  std::sort(world.objects.begin(), world.objects.end(),
            [](const PlacedObject& a, const PlacedObject& b) { return a.instance < b.instance; });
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
  // The parked vehicles stand apart, each with its pose, for scene edits.
  std::vector<uint32_t> parked;
  for (const InstanceInfo& info : world.instances) {
    if (info.kind == "parked_car") parked.push_back(info.id);
  }
  SplitOffInstances(world, parked);
  if (world.instances.size() > 65535) {
    throw Error("synthetic world: " + std::to_string(world.instances.size()) +
                " object instances do not fit 16-bit instance images; use fewer frames or "
                "lower densities");
  }
  return world;
}

}  // namespace semap::synth
