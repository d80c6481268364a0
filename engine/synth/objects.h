#pragma once
// The objects of the street, each built in its own frame (origin on the ground, x right, y down,
// z forward) by a ModelBuilder whose transform places it. Shapes are simple but recognisable;
// every face gets the object's class and instance id.

#include <Eigen/Core>
#include <cstdint>

#include "core/label_set.h"
#include "synth/model.h"
#include "synth/random.h"

namespace semap::synth {

/// Class ids of the road13 label set, looked up by name.
struct ClassIds {
  uint8_t road = 0, building = 0, vehicle = 0, pedestrian = 0, pavement = 0, tree = 0,
          misc_vegetation = 0, sky = 0, street_bollard = 0, shop_sign = 0, post_pole = 0,
          wall_fence = 0, street_signage = 0;
  /// Throws semap::Error naming the missing class when `labels` lacks one of the 13 classes.
  static ClassIds FromLabelSet(const LabelSet& labels);
};

struct CarShape {
  double length_m = 4.2, width_m = 1.8, height_m = 1.5;
  Eigen::Vector3f paint{0.6f, 0.1f, 0.1f};
  uint32_t seed = 0;
};
CarShape RandomCarShape(Rng& rng);
/// Body, cabin with windows, wheels and lights; z forward.
void AddCar(const CarShape& shape, const ClassIds& ids, uint32_t instance, ModelBuilder* builder);
/// Legs, torso, arms and head from boxes, in random clothes; about 1.6-1.9 m tall, facing +z.
void AddPedestrian(Rng& rng, const ClassIds& ids, uint32_t instance, ModelBuilder* builder);

struct TreeShape {
  double trunk_radius_m = 0.15, trunk_height_m = 3.0;
  double canopy_radius_m = 2.0, canopy_height_m = 2.0;  ///< horizontal and vertical semi-axes
  uint32_t seed = 0;
};
TreeShape RandomTreeShape(Rng& rng);
/// Trunk and lumpy canopy (class tree).
void AddTree(const TreeShape& shape, const ClassIds& ids, uint32_t instance, ModelBuilder* builder);

/// A 7 m lamp post whose arm reaches 1.6 m along +z (class post-pole).
void AddStreetLamp(const ClassIds& ids, uint32_t instance, ModelBuilder* builder);
/// A sign plate (class street-signage, its own instance) facing +z on a 2.7 m pole (post-pole).
void AddStreetSign(const ClassIds& ids, uint32_t pole_instance, uint32_t plate_instance,
                   uint32_t seed, ModelBuilder* builder);
/// A 0.95 m bollard (class street-bollard).
void AddBollard(const ClassIds& ids, uint32_t instance, ModelBuilder* builder);

struct BuildingShape {
  double width_m = 12, depth_m = 10, height_m = 12;
  double floor_height_m = 3.2, window_spacing_m = 2.6;
  bool brick = false;
  Eigen::Vector3f color{0.8f, 0.75f, 0.6f};
  uint32_t seed = 0;
};
BuildingShape RandomBuildingShape(Rng& rng, double width_m, double depth_m, double min_height_m,
                                  double max_height_m);
/// A building whose street facade is centred on the origin, spanning x in [-w/2, w/2], z in
/// [0, depth] (into the lot), from 1 m below the ground to its height. With a shop front and a
/// sign board (class shop-sign, instance `sign_instance`) when sign_instance is not 0.
void AddBuilding(const BuildingShape& shape, const ClassIds& ids, uint32_t instance,
                 uint32_t sign_instance, ModelBuilder* builder);

/// A hedge (misc-vegetation) of `length_m` along x, centred on the origin.
void AddHedge(double length_m, double height_m, double thickness_m, const ClassIds& ids,
              uint32_t instance, uint32_t seed, ModelBuilder* builder);
/// A brick wall or a wooden fence (wall-fence) of `length_m` along x, centred on the origin.
void AddWall(double length_m, double height_m, bool fence, const ClassIds& ids, uint32_t instance,
             uint32_t seed, ModelBuilder* builder);

}  // namespace semap::synth
