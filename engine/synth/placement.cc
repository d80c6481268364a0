#include "synth/placement.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "core/error.h"

namespace semap::synth {
namespace {

constexpr double kOccupancyCellM = 0.5;
constexpr uint8_t kGroundLayer = 1;  ///< footprints on the ground
constexpr uint8_t kTallLayer = 2;    ///< space above 2.5 m (canopies, buildings, poles)

int64_t CellKey(int64_t i, int64_t j) { return (i << 32) ^ (j & 0xFFFFFFFF); }

/// An oriented rectangle on the ground.
struct Footprint {
  Eigen::Vector2d centre{0, 0};
  Eigen::Vector2d axis{1, 0};  ///< unit, along half_length
  double half_length = 0, half_width = 0;

  Footprint Grown(double margin) const {
    return {centre, axis, half_length + margin, half_width + margin};
  }
  /// Points covering the rectangle at most `step` apart, corners and edges included.
  template <typename F>
  void ForEachSample(double step, F&& f) const {
    const int nl = std::max(1, static_cast<int>(std::ceil(2 * half_length / step)));
    const int nw = std::max(1, static_cast<int>(std::ceil(2 * half_width / step)));
    const Eigen::Vector2d across(-axis.y(), axis.x());
    for (int i = 0; i <= nl; ++i) {
      for (int j = 0; j <= nw; ++j) {
        f(centre + (-half_length + 2 * half_length * i / nl) * axis +
          (-half_width + 2 * half_width * j / nw) * across);
      }
    }
  }
};

/// Which layers of which 0.5 m cells are taken.
class Occupancy {
 public:
  bool Free(const Footprint& footprint, uint8_t layers) const {
    bool free = true;
    ForEachCell(footprint, [&](int64_t key) {
      const auto it = cells_.find(key);
      if (it != cells_.end() && (it->second & layers) != 0) free = false;
    });
    return free;
  }
  void Mark(const Footprint& footprint, uint8_t layers) {
    ForEachCell(footprint, [&](int64_t key) { cells_[key] |= layers; });
  }

 private:
  template <typename F>
  void ForEachCell(const Footprint& footprint, F&& f) const {
    // Sampling at a quarter cell touches every cell the rectangle overlaps.
    footprint.ForEachSample(0.25 * kOccupancyCellM, [&](const Eigen::Vector2d& p) {
      f(CellKey(static_cast<int64_t>(std::floor(p.x() / kOccupancyCellM)),
                static_cast<int64_t>(std::floor(p.y() / kOccupancyCellM))));
    });
  }
  std::unordered_map<int64_t, uint8_t> cells_;
};

/// A place beside a street: `side` +1 right of the direction of travel, -1 left.
struct StreetSpot {
  const Polyline* line = nullptr;
  double s = 0;
  int side = 1;

  Eigen::Vector2d along() const { return line->DirectionAt(s, 3.0); }
  /// Unit horizontal vector from the street towards this side.
  Eigen::Vector2d outward() const { return side * RightOf(along()); }
  Eigen::Vector2d At(double distance_m) const {
    return Horizontal(line->PointAt(s)) + distance_m * outward();
  }
};

class Placer {
 public:
  Placer(const PlacementContext& context, Rng& rng, ModelBuilder* builder,
         std::vector<InstanceInfo>* instances)
      : c_(context), rng_(rng), builder_(builder), instances_(instances) {
    const ZoneLimits limits = c_.options.Limits();
    road_m_ = limits.road_m;
    pavement_m_ = limits.pavement_m;
  }

  void PlaceAll() {
    // Big things first, so that small ones fill the space left.
    ForEachSide([&](const Polyline& line, int side) { PlaceBuildingRow(line, side, false); });
    ForEachSide([&](const Polyline& line, int side) { PlaceBuildingRow(line, side, true); });
    ForEachSide([&](const Polyline& line, int side) { PlaceLamps(line, side); });
    ForEachSide([&](const Polyline& line, int side) { PlaceTrees(line, side); });
    ForEachSide([&](const Polyline& line, int side) { PlaceSignsAndBollards(line, side); });
    ForEachSide([&](const Polyline& line, int side) { PlaceParkedCars(line, side); });
    ForEachSide([&](const Polyline& line, int side) { PlacePedestrians(line, side); });
  }

 private:
  template <typename F>
  void ForEachSide(F&& f) {
    for (const Polyline& line : c_.streets.centrelines()) {
      for (const int side : {1, -1}) f(line, side);
    }
  }

  uint32_t NewInstance(uint8_t label, const char* kind) {
    const auto id = static_cast<uint32_t>(instances_->size() + 1);
    instances_->push_back({id, label, kind});
    return id;
  }

  /// True when every sample of `footprint` is between d_min and d_max from all centre lines.
  bool Within(const Footprint& footprint, double d_min, double d_max) const {
    bool ok = true;
    footprint.ForEachSample(0.5, [&](const Eigen::Vector2d& p) {
      if (!ok) return;
      const double d = c_.zones.DistanceAt(p);
      ok = d >= d_min && d <= d_max;
    });
    return ok;
  }

  /// Places the builder at `xz` on the ground (raised unless on the road), z along `forward`.
  void PlaceAt(const Eigen::Vector2d& xz, const Eigen::Vector2d& forward, bool on_road) {
    const double y = c_.ground.RoadY(xz) - (on_road ? 0.0 : c_.options.kerb_height_m);
    builder_->SetTransform(LevelPose(xz, y, forward));
  }

  void PlaceBuildingRow(const Polyline& line, int side, bool back_row) {
    const WorldOptions& o = c_.options;
    const double corridor = o.corridor_m;
    for (double s = rng_.Uniform(0, 6); s < line.length();) {
      const double width = back_row ? rng_.Uniform(10, 24) : rng_.Uniform(8, 22);
      const double setback = back_row              ? rng_.Uniform(15, 19)
                             : rng_.Bernoulli(0.4) ? rng_.Uniform(0.2, 0.8)
                                                   : rng_.Uniform(1.5, 5.0);
      const double front = pavement_m_ + setback;
      const double depth =
          std::min(back_row ? rng_.Uniform(8, 14) : rng_.Uniform(8, 16), corridor - 1.5 - front);
      const double gap = rng_.Bernoulli(0.5) ? 0.4 : rng_.Uniform(1.5, 5);
      double placed_width = 0;
      for (const double w : {width, 0.6 * width}) {
        if (depth < 5 || placed_width > 0) break;
        const StreetSpot spot{&line, s + w / 2, side};
        const Eigen::Vector2d outward = spot.outward();
        const Footprint footprint{spot.At(front + depth / 2), RightOf(outward), w / 2, depth / 2};
        if (!Within(footprint, pavement_m_ + 0.15, corridor - 0.5) ||
            !occupancy_.Free(footprint.Grown(0.2), kGroundLayer | kTallLayer)) {
          continue;
        }
        occupancy_.Mark(footprint.Grown(0.2), kGroundLayer | kTallLayer);
        const BuildingShape shape = RandomBuildingShape(
            rng_, w, depth,
            back_row ? std::max(o.min_building_height_m, 10.0) : o.min_building_height_m,
            o.max_building_height_m);
        const bool shop = !back_row && w >= 7 && rng_.Bernoulli(0.5);
        const uint32_t id = NewInstance(c_.ids.building, "building");
        const uint32_t sign_id = shop ? NewInstance(c_.ids.shop_sign, "shop_sign") : 0;
        PlaceAt(spot.At(front), outward, false);
        AddBuilding(shape, c_.ids, id, sign_id, builder_);
        if (!back_row && setback >= 1.8) AddFrontYard(line, side, s + w / 2, w, setback);
        placed_width = w;
      }
      if (placed_width > 0 && !back_row && gap >= 1.5) {
        AddGapWall(line, side, s + placed_width + gap / 2, gap, front);
      }
      s += (placed_width > 0 ? placed_width : 3.0) + gap;
    }
  }

  /// A hedge or low wall along the front of a lot with a front yard.
  void AddFrontYard(const Polyline& line, int side, double s, double width, double setback) {
    const StreetSpot spot{&line, s, side};
    const double d = pavement_m_ + 0.5;
    const double length = width - 0.8;
    const Footprint footprint{spot.At(d), RightOf(spot.outward()), length / 2, 0.35};
    if (rng_.Bernoulli(0.35) || !Within(footprint, pavement_m_ + 0.05, d + setback) ||
        !occupancy_.Free(footprint, kGroundLayer)) {
      return;
    }
    occupancy_.Mark(footprint, kGroundLayer);
    PlaceAt(spot.At(d), spot.outward(), false);
    const uint32_t seed = static_cast<uint32_t>(rng_.Bits());
    if (rng_.Bernoulli(0.65)) {
      AddHedge(length, rng_.Uniform(0.8, 1.4), 0.6, c_.ids,
               NewInstance(c_.ids.misc_vegetation, "hedge"), seed, builder_);
    } else {
      AddWall(length, rng_.Uniform(0.6, 1.1), false, c_.ids, NewInstance(c_.ids.wall_fence, "wall"),
              seed, builder_);
    }
  }

  /// A wall or fence closing the gap between two lots, on the facade line.
  void AddGapWall(const Polyline& line, int side, double s, double gap, double front) {
    const StreetSpot spot{&line, s, side};
    const Footprint footprint{spot.At(front), RightOf(spot.outward()), gap / 2 + 0.3, 0.2};
    if (!Within(footprint, pavement_m_ + 0.05, c_.options.corridor_m) ||
        !occupancy_.Free(footprint.Grown(-0.25), kGroundLayer)) {
      return;
    }
    occupancy_.Mark(footprint, kGroundLayer);
    PlaceAt(spot.At(front), spot.outward(), false);
    const bool fence = rng_.Bernoulli(0.5);
    AddWall(gap + 0.6, rng_.Uniform(1.4, 2.2), fence, c_.ids,
            NewInstance(c_.ids.wall_fence, fence ? "fence" : "wall"),
            static_cast<uint32_t>(rng_.Bits()), builder_);
  }

  void PlaceLamps(const Polyline& line, int side) {
    const double spacing = c_.options.lamp_spacing_m;
    for (double s = rng_.Uniform(0, spacing); s < line.length();
         s += spacing * rng_.Uniform(0.9, 1.1)) {
      const StreetSpot spot{&line, s, side};
      const Footprint footprint{spot.At(road_m_ + 0.45), spot.along(), 0.25, 0.25};
      if (!Within(footprint, road_m_ + 0.15, pavement_m_) ||
          !occupancy_.Free(footprint, kGroundLayer | kTallLayer)) {
        continue;
      }
      occupancy_.Mark(footprint.Grown(0.3), kGroundLayer | kTallLayer);
      PlaceAt(footprint.centre, -spot.outward(), false);  // the arm reaches over the road
      AddStreetLamp(c_.ids, NewInstance(c_.ids.post_pole, "street_lamp"), builder_);
    }
  }

  void PlaceTrees(const Polyline& line, int side) {
    for (double s = rng_.Uniform(0, 10); s < line.length(); s += rng_.Uniform(9, 17)) {
      if (!rng_.Bernoulli(c_.options.tree_density)) continue;
      const StreetSpot spot{&line, s, side};
      TreeShape shape = RandomTreeShape(rng_);
      const Eigen::Vector2d at = spot.At(road_m_ + 1.0);
      const Footprint trunk{at, spot.along(), 0.35, 0.35};
      if (!Within(trunk, road_m_ + 0.5, pavement_m_) || !occupancy_.Free(trunk, kGroundLayer)) {
        continue;
      }
      // Shrink the canopy until it clears buildings, poles and other canopies.
      bool fits = false;
      for (int attempt = 0; attempt < 3 && !fits; ++attempt) {
        const Footprint canopy{at, spot.along(), shape.canopy_radius_m, shape.canopy_radius_m};
        fits = occupancy_.Free(canopy, kTallLayer);
        if (!fits) shape.canopy_radius_m *= 0.75;
      }
      if (!fits || shape.canopy_radius_m < 1.0) continue;
      occupancy_.Mark(trunk, kGroundLayer);
      occupancy_.Mark({at, spot.along(), shape.canopy_radius_m, shape.canopy_radius_m}, kTallLayer);
      PlaceAt(at, spot.along(), false);
      AddTree(shape, c_.ids, NewInstance(c_.ids.tree, "tree"), builder_);
    }
  }

  void PlaceSignsAndBollards(const Polyline& line, int side) {
    for (double s = rng_.Uniform(5, 40); s < line.length(); s += rng_.Uniform(35, 80)) {
      const StreetSpot spot{&line, s, side};
      const Footprint footprint{spot.At(road_m_ + 0.35), spot.along(), 0.2, 0.2};
      if (!Within(footprint, road_m_ + 0.1, pavement_m_) ||
          !occupancy_.Free(footprint, kGroundLayer | kTallLayer)) {
        continue;
      }
      occupancy_.Mark(footprint, kGroundLayer | kTallLayer);
      // Plates face the traffic approaching on this side's lane.
      PlaceAt(footprint.centre, -side * spot.along(), false);
      const uint32_t pole = NewInstance(c_.ids.post_pole, "sign_pole");
      const uint32_t plate = NewInstance(c_.ids.street_signage, "sign_plate");
      AddStreetSign(c_.ids, pole, plate, static_cast<uint32_t>(rng_.Bits()), builder_);
    }
    for (double s = rng_.Uniform(10, 50); s < line.length(); s += rng_.Uniform(30, 70)) {
      if (!rng_.Bernoulli(0.5)) continue;
      const int count = rng_.UniformInt(3, 6);
      for (int k = 0; k < count; ++k) {
        const StreetSpot spot{&line, s + 1.5 * k, side};
        const Footprint footprint{spot.At(road_m_ + 0.3), spot.along(), 0.15, 0.15};
        if (!Within(footprint, road_m_ + 0.1, pavement_m_) ||
            !occupancy_.Free(footprint.Grown(0.2), kGroundLayer)) {
          continue;
        }
        occupancy_.Mark(footprint.Grown(0.2), kGroundLayer);
        PlaceAt(footprint.centre, spot.along(), false);
        AddBollard(c_.ids, NewInstance(c_.ids.street_bollard, "bollard"), builder_);
      }
    }
  }

  void PlaceParkedCars(const Polyline& line, int side) {
    const double strip = c_.options.parking_width_m;
    for (double s = rng_.Uniform(0, 5); s < line.length();) {
      const CarShape shape = RandomCarShape(rng_);
      const double gap = rng_.Uniform(0.6, 2.5);
      const StreetSpot spot{&line, s + shape.length_m / 2, side};
      const Eigen::Vector2d at = spot.At(road_m_ - 0.25 - shape.width_m / 2);
      const Footprint footprint{at, spot.along(), shape.length_m / 2, shape.width_m / 2};
      if (rng_.Bernoulli(c_.options.parked_car_density) &&
          Within(footprint, road_m_ - strip - 0.05, road_m_) &&
          occupancy_.Free(footprint.Grown(0.3), kGroundLayer)) {
        occupancy_.Mark(footprint.Grown(0.3), kGroundLayer);
        PlaceAt(at, side * spot.along(), true);  // parked in the direction of its lane
        AddCar(shape, c_.ids, NewInstance(c_.ids.vehicle, "parked_car"), builder_);
      }
      s += shape.length_m + gap;
    }
  }

  void PlacePedestrians(const Polyline& line, int side) {
    if (c_.options.pedestrians_per_100m <= 0) return;
    const double spacing = 100.0 / c_.options.pedestrians_per_100m;
    for (double s = rng_.Uniform(0, spacing); s < line.length();
         s += spacing * rng_.Uniform(0.3, 1.7)) {
      const StreetSpot spot{&line, s, side};
      const Eigen::Vector2d at = spot.At(rng_.Uniform(road_m_ + 1.3, pavement_m_ - 0.4));
      const Footprint footprint{at, spot.along(), 0.3, 0.3};
      if (!Within(footprint, road_m_ + 0.6, pavement_m_ + 0.3) ||
          !occupancy_.Free(footprint, kGroundLayer)) {
        continue;
      }
      occupancy_.Mark(footprint, kGroundLayer);
      const double turn = rng_.Uniform(-0.3, 0.3);
      const Eigen::Vector2d heading =
          Eigen::Rotation2Dd(turn) *
          (rng_.Bernoulli(0.5) ? spot.along() : Eigen::Vector2d(-spot.along()));
      PlaceAt(at, heading, false);
      AddPedestrian(rng_, c_.ids, NewInstance(c_.ids.pedestrian, "pedestrian"), builder_);
    }
  }

  const PlacementContext& c_;
  Rng& rng_;
  ModelBuilder* builder_;
  std::vector<InstanceInfo>* instances_;
  Occupancy occupancy_;
  double road_m_ = 0, pavement_m_ = 0;
};

}  // namespace

void AddLaneMarkings(const PlacementContext& context, ModelBuilder* builder) {
  constexpr double kPieceM = 0.5, kLineWidthM = 0.12, kLiftM = 0.01;
  constexpr double kDashPeriodM = 9.0, kDashM = 3.0;
  Surface paint;
  paint.material = Material::kLaneMarking;
  paint.color = {0.86f, 0.86f, 0.84f};
  const uint32_t surface = builder->AddSurface(paint);
  builder->SetTransform(Pose::Identity());
  builder->SetPart(context.ids.road, 0);
  const double road_m = context.options.Limits().road_m;
  const double lane = context.options.lane_width_m;
  // Marked places (1 m cells) -> (street, arc length), to skip a street's second pass.
  std::unordered_map<int64_t, std::vector<std::pair<int, double>>> marked;
  const auto& lines = context.streets.centrelines();
  for (int street = 0; street < static_cast<int>(lines.size()); ++street) {
    const Polyline& line = lines[street];
    for (const double offset : {-lane, 0.0, lane}) {
      for (double s = 0; s + kPieceM <= line.length(); s += kPieceM) {
        if (offset == 0.0 && std::fmod(s, kDashPeriodM) >= kDashM) continue;
        const Eigen::Vector2d mid = Horizontal(line.OffsetPointAt(s + kPieceM / 2, offset));
        if (context.streets.DistanceTo(mid, road_m + 1.5, street) < road_m + 1.5) continue;
        const int64_t ci = std::floor(mid.x()), cj = std::floor(mid.y());
        bool taken = false;
        for (int64_t i = ci - 1; i <= ci + 1 && !taken; ++i) {
          for (int64_t j = cj - 1; j <= cj + 1 && !taken; ++j) {
            const auto it = marked.find(CellKey(i, j));
            if (it == marked.end()) continue;
            for (const auto& [other, other_s] : it->second) {
              taken |= other != street || std::abs(other_s - s) > 20;
            }
          }
        }
        if (taken) continue;
        marked[CellKey(ci, cj)].emplace_back(street, s);
        std::array<Vec3, 4> corners;
        for (int k = 0; k < 4; ++k) {
          const double at = s + (k == 1 || k == 2 ? kPieceM : 0.0);
          const double lateral = offset + (k >= 2 ? 0.5 : -0.5) * kLineWidthM;
          const Eigen::Vector2d xz = Horizontal(line.OffsetPointAt(at, lateral));
          corners[k] = Vec3(xz.x(), context.ground.RoadY(xz) - kLiftM, xz.y());
        }
        builder->AddQuad(corners[0], corners[1], corners[2], corners[3], surface, Vec3(0, -1, 0));
      }
    }
  }
}

void PlaceObjects(const PlacementContext& context, Rng& rng, ModelBuilder* builder,
                  std::vector<InstanceInfo>* instances) {
  Placer placer(context, rng, builder, instances);
  placer.PlaceAll();
  builder->SetTransform(Pose::Identity());
}

std::vector<MovingVehicle> PlaceMovingVehicles(const PlacementContext& context, Rng& rng,
                                               std::vector<InstanceInfo>* instances) {
  // The opposite lane, traversed against the camera's direction, on the road surface.
  const Polyline& street = context.streets.centrelines().front();
  std::vector<Vec3> points = street.Offset(-0.5 * context.options.lane_width_m, 1.0).points();
  for (Vec3& p : points) p.y() = context.ground.RoadY(Horizontal(p));
  const Polyline lane = Polyline(points).Reversed();
  std::vector<MovingVehicle> vehicles;
  const double spacing = context.options.moving_vehicle_spacing_m;
  for (double s = rng.Uniform(0, spacing); s < lane.length();
       s += spacing * rng.Uniform(0.5, 1.5)) {
    MovingVehicle vehicle;
    vehicle.instance = static_cast<uint32_t>(instances->size() + 1);
    instances->push_back({vehicle.instance, context.ids.vehicle, "moving_car"});
    ModelBuilder builder(&vehicle.model);
    AddCar(RandomCarShape(rng), context.ids, vehicle.instance, &builder);
    vehicle.lane = lane;
    vehicle.start_s_m = s;
    vehicle.speed_mps = rng.Uniform(6, 11);
    vehicles.push_back(std::move(vehicle));
  }
  return vehicles;
}

}  // namespace semap::synth
