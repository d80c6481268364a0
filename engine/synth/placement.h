#pragma once
// Places the objects of the world along the streets, only where the zoning allows and without
// overlaps (an occupancy grid), so that loops and revisits of a street never put a building on
// a road. Internal to synth/world.cc.

#include <vector>

#include "synth/objects.h"
#include "synth/street.h"
#include "synth/world.h"
#include "synth/zoning.h"

namespace semap::synth {

struct PlacementContext {
  const StreetNetwork& streets;
  const ZoneField& zones;
  const GroundHeight& ground;
  const WorldOptions& options;
  const ClassIds& ids;
};

/// Dashed centre lines and solid lane edge lines, 1 cm above the road, left out at junctions
/// and where another pass of the drive already marked the street (class road, instance 0).
void AddLaneMarkings(const PlacementContext& context, ModelBuilder* builder);

/// Buildings with shop signs, walls, fences and hedges, trees, lamps, signs, bollards, parked
/// cars and pedestrians; appends their instances.
void PlaceObjects(const PlacementContext& context, Rng& rng, ModelBuilder* builder,
                  std::vector<InstanceInfo>* instances);

/// Traffic in the lane opposite the camera's on the driven street.
std::vector<MovingVehicle> PlaceMovingVehicles(const PlacementContext& context, Rng& rng,
                                               std::vector<InstanceInfo>* instances);

}  // namespace semap::synth
