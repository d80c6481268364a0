#include "synth/objects.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/error.h"

namespace semap::synth {
namespace {

using Color = Eigen::Vector3f;

Surface Plain(Material material, const Color& color, uint32_t seed) {
  Surface surface;
  surface.material = material;
  surface.mapping = Mapping::kBox;
  surface.color = color;
  surface.seed = seed;
  return surface;
}

Color Jitter(Rng& rng, const Color& color, float amount) {
  return (color * static_cast<float>(1 + amount * (2 * rng.Uniform() - 1))).cwiseMin(1.0f);
}

/// A rotation taking the local y axis to local z (cylinders around z).
Pose YToZ() {
  Pose pose = Pose::Identity();
  pose.linear() = Eigen::AngleAxisd(std::numbers::pi / 2, Vec3::UnitX()).toRotationMatrix();
  return pose;
}

/// A rotation taking the local y axis to local x (cylinders around x).
Pose YToX() {
  Pose pose = Pose::Identity();
  pose.linear() = Eigen::AngleAxisd(-std::numbers::pi / 2, Vec3::UnitZ()).toRotationMatrix();
  return pose;
}

Pose Translation(const Vec3& t) {
  Pose pose = Pose::Identity();
  pose.translation() = t;
  return pose;
}

}  // namespace

ClassIds ClassIds::FromLabelSet(const LabelSet& labels) {
  ClassIds ids;
  ids.road = labels.IdOfOrThrow("road");
  ids.building = labels.IdOfOrThrow("building");
  ids.vehicle = labels.IdOfOrThrow("vehicle");
  ids.pedestrian = labels.IdOfOrThrow("pedestrian");
  ids.pavement = labels.IdOfOrThrow("pavement");
  ids.tree = labels.IdOfOrThrow("tree");
  ids.misc_vegetation = labels.IdOfOrThrow("misc-vegetation");
  ids.sky = labels.IdOfOrThrow("sky");
  ids.street_bollard = labels.IdOfOrThrow("street-bollard");
  ids.shop_sign = labels.IdOfOrThrow("shop-sign");
  ids.post_pole = labels.IdOfOrThrow("post-pole");
  ids.wall_fence = labels.IdOfOrThrow("wall-fence");
  ids.street_signage = labels.IdOfOrThrow("street-signage");
  return ids;
}

CarShape RandomCarShape(Rng& rng) {
  static const std::vector<Color> kPaints = {
      {0.92f, 0.92f, 0.9f},  {0.7f, 0.72f, 0.74f}, {0.08f, 0.08f, 0.09f}, {0.1f, 0.16f, 0.38f},
      {0.62f, 0.08f, 0.07f}, {0.3f, 0.31f, 0.33f}, {0.2f, 0.38f, 0.62f},  {0.16f, 0.3f, 0.2f},
      {0.72f, 0.64f, 0.5f},  {0.85f, 0.55f, 0.1f}};
  CarShape shape;
  shape.length_m = rng.Uniform(3.8, 4.9);
  shape.width_m = rng.Uniform(1.7, 1.9);
  shape.height_m = rng.Uniform(1.42, 1.62);
  shape.paint = Jitter(rng, rng.Pick(kPaints), 0.08f);
  shape.seed = static_cast<uint32_t>(rng.Bits());
  return shape;
}

void AddCar(const CarShape& shape, const ClassIds& ids, uint32_t instance, ModelBuilder* builder) {
  builder->SetPart(ids.vehicle, instance);
  const Pose frame = builder->transform();
  const double l = shape.length_m, w = shape.width_m, h = shape.height_m;
  const uint32_t paint = builder->AddSurface(Plain(Material::kCarPaint, shape.paint, shape.seed));
  const uint32_t tyre = builder->AddSurface(Plain(Material::kTyre, {0.05f, 0.05f, 0.05f}, 0));
  const uint32_t rim = builder->AddSurface(Plain(Material::kMetal, {0.55f, 0.56f, 0.58f}, 0));
  const uint32_t head = builder->AddSurface(Plain(Material::kLight, {0.95f, 0.93f, 0.85f}, 0));
  const uint32_t tail = builder->AddSurface(Plain(Material::kLight, {0.75f, 0.05f, 0.04f}, 0));
  const uint32_t plate = builder->AddSurface(Plain(Material::kLight, {0.9f, 0.9f, 0.88f}, 0));
  const double belt = 0.95;  // height of the window line
  // Lower body, then the cabin (glass all round, paint on the roof), shifted to the rear.
  builder->AddBox({-w / 2, -belt, -l / 2}, {w / 2, -0.3, l / 2}, paint);
  const double cabin_front = l / 2 - 0.3 * l, cabin_back = -l / 2 + 0.18 * l;
  const double cw = w / 2 - 0.1;  // cabin half width
  Surface window = Plain(Material::kCarWindow, shape.paint, shape.seed);
  window.height = static_cast<float>(h - 0.06 - belt);
  window.width = static_cast<float>(cabin_front - cabin_back);
  window.variant = 1;
  const Vec3 up(0, -1, 0);
  const uint32_t left =
      builder->AddPlanarSurface(window, {-cw, -belt, cabin_front}, {0, 0, -1}, up);
  const uint32_t right = builder->AddPlanarSurface(window, {cw, -belt, cabin_back}, {0, 0, 1}, up);
  window.width = static_cast<float>(2 * cw);
  window.variant = 0;
  const uint32_t rear = builder->AddPlanarSurface(window, {-cw, -belt, cabin_back}, {1, 0, 0}, up);
  const uint32_t front =
      builder->AddPlanarSurface(window, {cw, -belt, cabin_front}, {-1, 0, 0}, up);
  builder->AddBox({-cw, -h + 0.06, cabin_back}, {cw, -belt, cabin_front},
                  {left, right, paint, paint, rear, front});
  builder->AddBox({-w / 2 + 0.08, -h, cabin_back - 0.05},
                  {w / 2 - 0.08, -h + 0.06, cabin_front + 0.05}, paint);
  for (const double side : {-1.0, 1.0}) {
    // Lights and number plates on the front (+z) and rear (-z) faces.
    builder->AddBox({side > 0 ? w / 2 - 0.42 : -w / 2 + 0.08, -0.82, l / 2},
                    {side > 0 ? w / 2 - 0.08 : -w / 2 + 0.42, -0.7, l / 2 + 0.02}, head);
    builder->AddBox({side > 0 ? w / 2 - 0.36 : -w / 2 + 0.08, -0.86, -l / 2 - 0.02},
                    {side > 0 ? w / 2 - 0.08 : -w / 2 + 0.36, -0.72, -l / 2}, tail);
  }
  builder->AddBox({-0.26, -0.56, l / 2}, {0.26, -0.45, l / 2 + 0.015}, plate);
  builder->AddBox({-0.26, -0.62, -l / 2 - 0.015}, {0.26, -0.51, -l / 2}, plate);
  // Wheels stick out of the body by 3 cm, with a rim disc on the outer side.
  const double radius = 0.31, axle = l / 2 - 0.75;
  for (const double side : {-1.0, 1.0}) {
    for (const double z : {-axle, axle}) {
      const double outer = side * (w / 2 + 0.03), inner = side * (w / 2 - 0.19);
      // In the wheel frame the axle is the local y axis, along the car's x axis.
      builder->SetTransform(frame * Translation({0, -radius, z}) * YToX());
      builder->AddCylinder({0, 0, 0}, radius, inner, outer, 14, tyre);
      builder->AddCylinder({0, 0, 0}, 0.6 * radius, outer - side * 0.005, outer + side * 0.01, 10,
                           rim);
    }
  }
  builder->SetTransform(frame);
}

void AddPedestrian(Rng& rng, const ClassIds& ids, uint32_t instance, ModelBuilder* builder) {
  static const std::vector<Color> kTrousers = {{0.12f, 0.16f, 0.3f},
                                               {0.08f, 0.08f, 0.09f},
                                               {0.35f, 0.35f, 0.37f},
                                               {0.6f, 0.52f, 0.38f},
                                               {0.25f, 0.2f, 0.15f}};
  static const std::vector<Color> kTops = {
      {0.7f, 0.1f, 0.1f}, {0.15f, 0.3f, 0.6f}, {0.9f, 0.9f, 0.88f}, {0.2f, 0.45f, 0.25f},
      {0.1f, 0.1f, 0.1f}, {0.85f, 0.7f, 0.2f}, {0.5f, 0.3f, 0.5f},  {0.55f, 0.4f, 0.3f}};
  static const std::vector<Color> kSkins = {
      {0.87f, 0.7f, 0.58f}, {0.75f, 0.55f, 0.4f}, {0.5f, 0.34f, 0.24f}, {0.32f, 0.22f, 0.16f}};
  static const std::vector<Color> kHair = {
      {0.08f, 0.06f, 0.05f}, {0.35f, 0.22f, 0.1f}, {0.7f, 0.58f, 0.35f}, {0.5f, 0.5f, 0.5f}};
  builder->SetPart(ids.pedestrian, instance);
  const uint32_t seed = static_cast<uint32_t>(rng.Bits());
  const uint32_t legs = builder->AddSurface(Plain(Material::kCloth, rng.Pick(kTrousers), seed));
  const uint32_t top =
      builder->AddSurface(Plain(Material::kCloth, Jitter(rng, rng.Pick(kTops), 0.1f), seed + 1));
  const uint32_t skin = builder->AddSurface(Plain(Material::kSkin, rng.Pick(kSkins), seed));
  const uint32_t hair = builder->AddSurface(Plain(Material::kCloth, rng.Pick(kHair), seed + 2));
  const double s = rng.Uniform(0.92, 1.08);  // height scale: 1.61 m to 1.89 m
  const double stride = rng.Uniform(-0.18, 0.18);
  builder->AddBox({-0.17, -0.86 * s, -0.08 + stride}, {-0.03, 0, 0.08 + stride}, legs);
  builder->AddBox({0.03, -0.86 * s, -0.08 - stride}, {0.17, 0, 0.08 - stride}, legs);
  builder->AddBox({-0.21, -1.45 * s, -0.12}, {0.21, -0.84 * s, 0.12}, top);
  builder->AddBox({-0.29, -1.42 * s, -0.06 - 0.5 * stride}, {-0.21, -0.82 * s, 0.06 - 0.5 * stride},
                  top);
  builder->AddBox({0.21, -1.42 * s, -0.06 + 0.5 * stride}, {0.29, -0.82 * s, 0.06 + 0.5 * stride},
                  top);
  builder->AddBox({-0.05, -1.52 * s, -0.05}, {0.05, -1.44 * s, 0.05}, skin);
  builder->AddBox({-0.1, -1.72 * s, -0.11}, {0.1, -1.5 * s, 0.11}, skin);
  builder->AddBox({-0.11, -1.75 * s, -0.12}, {0.11, -1.67 * s, 0.1}, hair);
}

TreeShape RandomTreeShape(Rng& rng) {
  TreeShape shape;
  shape.trunk_radius_m = rng.Uniform(0.11, 0.2);
  shape.trunk_height_m = rng.Uniform(2.6, 3.6);
  shape.canopy_radius_m = rng.Uniform(1.5, 2.3);
  shape.canopy_height_m = rng.Uniform(1.6, 2.6);
  shape.seed = static_cast<uint32_t>(rng.Bits());
  return shape;
}

void AddTree(const TreeShape& shape, const ClassIds& ids, uint32_t instance,
             ModelBuilder* builder) {
  builder->SetPart(ids.tree, instance);
  Rng rng(shape.seed);
  const uint32_t bark = builder->AddSurface(
      Plain(Material::kBark, Jitter(rng, {0.3f, 0.23f, 0.16f}, 0.15f), shape.seed));
  const uint32_t leaves = builder->AddSurface(
      Plain(Material::kFoliage, Jitter(rng, {0.2f, 0.36f, 0.12f}, 0.2f), shape.seed));
  const double top = shape.trunk_height_m + 0.6 * shape.canopy_height_m;
  builder->AddCylinder({0, 0, 0}, shape.trunk_radius_m, 0.05, -top, 8, bark);
  const double centre = shape.trunk_height_m + shape.canopy_height_m * 0.85;
  builder->AddEllipsoid({0, -centre, 0},
                        {shape.canopy_radius_m, shape.canopy_height_m, shape.canopy_radius_m}, 7,
                        12, leaves, 0.16, shape.seed);
}

void AddStreetLamp(const ClassIds& ids, uint32_t instance, ModelBuilder* builder) {
  builder->SetPart(ids.post_pole, instance);
  const uint32_t metal =
      builder->AddSurface(Plain(Material::kMetal, {0.38f, 0.4f, 0.4f}, instance));
  const uint32_t light = builder->AddSurface(Plain(Material::kLight, {0.92f, 0.9f, 0.78f}, 0));
  builder->AddCylinder({0, 0, 0}, 0.12, 0.05, -0.9, 10, metal);
  builder->AddCylinder({0, 0, 0}, 0.075, -0.9, -7.0, 8, metal);
  builder->AddBox({-0.05, -7.0, 0}, {0.05, -6.9, 1.4}, metal);
  builder->AddBox({-0.16, -7.08, 1.3}, {0.16, -6.88, 1.95},
                  {metal, metal, metal, light, metal, metal});
}

void AddStreetSign(const ClassIds& ids, uint32_t pole_instance, uint32_t plate_instance,
                   uint32_t seed, ModelBuilder* builder) {
  builder->SetPart(ids.post_pole, pole_instance);
  const Pose frame = builder->transform();
  const uint32_t metal = builder->AddSurface(Plain(Material::kMetal, {0.55f, 0.56f, 0.57f}, seed));
  builder->AddCylinder({0, 0, 0}, 0.035, 0.05, -2.75, 8, metal);
  builder->SetPart(ids.street_signage, plate_instance);
  const bool round = (seed & 1) != 0;
  Surface face;
  face.material = Material::kSignFace;
  face.variant = round ? 0 : 1;
  face.seed = seed;
  if (round) {
    face.width = face.height = 0.64f;
    face.color = {0.95f, 0.95f, 0.95f};
    const uint32_t sign =
        builder->AddPlanarSurface(face, {-0.32, -2.05, 0.04}, {1, 0, 0}, {0, -1, 0});
    builder->SetTransform(frame * Translation({0, -2.37, 0.02}) * YToZ());
    builder->AddCylinder({0, 0, 0}, 0.32, 0.0, 0.02, 20, metal, metal, sign);
  } else {
    face.width = 0.6f;
    face.height = 0.75f;
    face.color = {0.1f, 0.3f, 0.7f};
    const uint32_t sign =
        builder->AddPlanarSurface(face, {-0.3, -1.95, 0.04}, {1, 0, 0}, {0, -1, 0});
    builder->AddBox({-0.3, -2.7, 0.02}, {0.3, -1.95, 0.04},
                    {metal, metal, metal, metal, metal, sign});
  }
  builder->SetTransform(frame);
}

void AddBollard(const ClassIds& ids, uint32_t instance, ModelBuilder* builder) {
  builder->SetPart(ids.street_bollard, instance);
  const uint32_t body =
      builder->AddSurface(Plain(Material::kMetal, {0.16f, 0.17f, 0.17f}, instance));
  const uint32_t band = builder->AddSurface(Plain(Material::kLight, {0.85f, 0.85f, 0.82f}, 0));
  builder->AddCylinder({0, 0, 0}, 0.09, 0.05, -0.95, 10, body);
  builder->AddCylinder({0, 0, 0}, 0.095, -0.72, -0.8, 10, band);
}

BuildingShape RandomBuildingShape(Rng& rng, double width_m, double depth_m, double min_height_m,
                                  double max_height_m) {
  static const std::vector<Color> kPlaster = {
      {0.86f, 0.8f, 0.66f}, {0.8f, 0.7f, 0.6f},   {0.9f, 0.88f, 0.84f},  {0.72f, 0.74f, 0.7f},
      {0.85f, 0.66f, 0.5f}, {0.66f, 0.7f, 0.78f}, {0.78f, 0.58f, 0.52f}, {0.92f, 0.86f, 0.6f}};
  static const std::vector<Color> kBrick = {
      {0.55f, 0.25f, 0.18f}, {0.62f, 0.36f, 0.26f}, {0.45f, 0.22f, 0.17f}, {0.68f, 0.55f, 0.42f}};
  BuildingShape shape;
  shape.width_m = width_m;
  shape.depth_m = depth_m;
  shape.floor_height_m = rng.Uniform(2.9, 3.5);
  const int max_floors = std::max(2, static_cast<int>(max_height_m / shape.floor_height_m));
  const int min_floors =
      std::clamp(static_cast<int>(std::ceil(min_height_m / shape.floor_height_m)), 1, max_floors);
  shape.height_m = rng.UniformInt(min_floors, max_floors) * shape.floor_height_m + 0.6;
  shape.window_spacing_m = rng.Uniform(2.3, 3.4);
  shape.brick = rng.Bernoulli(0.35);
  shape.color = Jitter(rng, shape.brick ? rng.Pick(kBrick) : rng.Pick(kPlaster), 0.08f);
  shape.seed = static_cast<uint32_t>(rng.Bits());
  return shape;
}

void AddBuilding(const BuildingShape& shape, const ClassIds& ids, uint32_t instance,
                 uint32_t sign_instance, ModelBuilder* builder) {
  builder->SetPart(ids.building, instance);
  const double w = shape.width_m, d = shape.depth_m, h = shape.height_m;
  Surface wall;
  wall.material = shape.brick ? Material::kFacadeBrick : Material::kFacadePlaster;
  wall.color = shape.color;
  wall.height = static_cast<float>(h);
  wall.cell_u = static_cast<float>(shape.window_spacing_m);
  wall.cell_v = static_cast<float>(shape.floor_height_m);
  wall.seed = shape.seed;
  const Vec3 up(0, -1, 0);
  // Facades in the order -x, +x, -z (street), +z; u runs to the right seen from outside.
  std::array<uint32_t, 6> surfaces;
  wall.width = static_cast<float>(d);
  surfaces[0] = builder->AddPlanarSurface(wall, {-w / 2, 0, d}, {0, 0, -1}, up);
  surfaces[1] = builder->AddPlanarSurface(wall, {w / 2, 0, 0}, {0, 0, 1}, up);
  wall.width = static_cast<float>(w);
  wall.variant = sign_instance != 0 ? 1 : 0;
  surfaces[4] = builder->AddPlanarSurface(wall, {-w / 2, 0, 0}, {1, 0, 0}, up);
  wall.variant = 0;
  wall.seed = shape.seed ^ 0x5bd1e995u;
  surfaces[5] = builder->AddPlanarSurface(wall, {w / 2, 0, d}, {-1, 0, 0}, up);
  const uint32_t roof =
      builder->AddSurface(Plain(Material::kRoof, {0.32f, 0.3f, 0.3f}, shape.seed));
  surfaces[2] = surfaces[3] = roof;
  builder->AddBox({-w / 2, -h, 0}, {w / 2, 1.0, d}, surfaces);
  if (sign_instance == 0) return;

  // A sign board over the shop windows of the ground floor (see the facade shading).
  builder->SetPart(ids.shop_sign, sign_instance);
  Rng rng(shape.seed);
  static const std::vector<Color> kBoards = {{0.75f, 0.1f, 0.1f}, {0.1f, 0.2f, 0.5f},
                                             {0.1f, 0.4f, 0.2f},  {0.95f, 0.95f, 0.92f},
                                             {0.1f, 0.1f, 0.1f},  {0.9f, 0.65f, 0.1f}};
  const double sign_w = std::min(w - 1.0, rng.Uniform(0.45, 0.8) * w);
  const double ground_floor = 1.25 * shape.floor_height_m;
  const double y_top = -(ground_floor - 0.2), y_bottom = -(ground_floor - 0.95);
  Surface board;
  board.material = Material::kShopSign;
  board.color = rng.Pick(kBoards);
  board.width = static_cast<float>(sign_w);
  board.height = static_cast<float>(y_bottom - y_top);
  board.seed = shape.seed;
  const uint32_t face =
      builder->AddPlanarSurface(board, {-sign_w / 2, y_bottom, -0.14}, {1, 0, 0}, {0, -1, 0});
  const uint32_t edge = builder->AddSurface(Plain(Material::kMetal, {0.3f, 0.3f, 0.3f}, 0));
  builder->AddBox({-sign_w / 2, y_top, -0.14}, {sign_w / 2, y_bottom, 0},
                  {edge, edge, edge, edge, face, edge});
}

void AddHedge(double length_m, double height_m, double thickness_m, const ClassIds& ids,
              uint32_t instance, uint32_t seed, ModelBuilder* builder) {
  builder->SetPart(ids.misc_vegetation, instance);
  const uint32_t leaves = builder->AddSurface(Plain(Material::kHedge, {0.16f, 0.3f, 0.1f}, seed));
  builder->AddBox({-length_m / 2, -height_m, -thickness_m / 2},
                  {length_m / 2, 0.05, thickness_m / 2}, leaves);
}

void AddWall(double length_m, double height_m, bool fence, const ClassIds& ids, uint32_t instance,
             uint32_t seed, ModelBuilder* builder) {
  builder->SetPart(ids.wall_fence, instance);
  const double t = fence ? 0.05 : 0.25;
  Surface surface;
  surface.material = fence ? Material::kFence : Material::kBrickWall;
  surface.color = fence ? Color(0.45f, 0.32f, 0.2f) : Color(0.58f, 0.3f, 0.22f);
  surface.width = static_cast<float>(length_m);
  surface.height = static_cast<float>(height_m);
  surface.seed = seed;
  const Vec3 up(0, -1, 0);
  const uint32_t front =
      builder->AddPlanarSurface(surface, {-length_m / 2, 0, -t / 2}, {1, 0, 0}, up);
  const uint32_t back =
      builder->AddPlanarSurface(surface, {length_m / 2, 0, t / 2}, {-1, 0, 0}, up);
  const uint32_t rest = builder->AddSurface(Plain(surface.material, surface.color, seed));
  builder->AddBox({-length_m / 2, -height_m, -t / 2}, {length_m / 2, 0.3, t / 2},
                  {rest, rest, rest, rest, front, back});
}

}  // namespace semap::synth
