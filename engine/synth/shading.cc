#include "synth/shading.h"

#include <algorithm>
#include <cmath>

#include "synth/noise.h"
#include "synth/random.h"

namespace semap::synth {
namespace {

using Color = Eigen::Vector3f;

float Saturate(double x) { return static_cast<float>(std::clamp(x, 0.0, 1.0)); }

Color Mix(const Color& a, const Color& b, double t) {
  const float f = Saturate(t);
  return a * (1 - f) + b * f;
}

/// Fades a pattern of period `period_m` to its mean as it shrinks below ~2 pixels.
double Visibility(double period_m, double footprint_m) {
  return std::clamp((period_m / std::max(footprint_m, 1e-9) - 2.0) * 0.5, 0.0, 1.0);
}

/// Fine grain common to most materials: relative brightness variation of amplitude ~1.
float Grain(const Eigen::Vector2d& uv, double footprint, uint32_t seed, double coarse_m = 0.1,
            double fine_m = 0.004) {
  return Fbm(uv.x(), uv.y(), {coarse_m, fine_m, 0.8f}, footprint, seed);
}

/// Coverage of the union of two perpendicular families of joints (tiles, slabs, bricks).
double JointCoverage(double u, double v, double period_u, double period_v, double width,
                     double footprint) {
  const double ju = FilteredPulse(u, period_u, width, footprint);
  const double jv = FilteredPulse(v, period_v, width, footprint);
  return 1 - (1 - ju) * (1 - jv);
}

/// Bricks 24 x 7.5 cm in stretcher bond with 1 cm mortar.
Color Brick(const Eigen::Vector2d& uv, const Color& base, double fp, uint32_t seed) {
  constexpr double kLength = 0.25, kCourse = 0.085, kMortar = 0.012;
  const double row = std::floor(uv.y() / kCourse);
  const double u = uv.x() + (static_cast<int64_t>(row) % 2 != 0 ? 0.5 * kLength : 0.0);
  const double tint =
      (CellRandom(static_cast<int64_t>(std::floor(u / kLength)), static_cast<int64_t>(row), seed) -
       0.5) *
      Visibility(kCourse, fp);
  const Color brick = base * static_cast<float>(1 + 0.3 * tint + 0.12 * Grain(uv, fp, seed));
  const double mortar = JointCoverage(u, uv.y(), kLength, kCourse, kMortar, fp);
  return Mix(brick, Color(0.68f, 0.66f, 0.62f), mortar);
}

Color Plaster(const Eigen::Vector2d& uv, const Color& base, double fp, uint32_t seed) {
  const float stain = Fbm(uv.x(), uv.y(), {3.0, 0.25, 0.5f}, fp, seed + 7);
  return base * (1 + 0.07f * stain + 0.1f * Grain(uv, fp, seed));
}

/// An axis-aligned rectangle's box-filtered coverage at (u, v).
double RectCoverage(const Eigen::Vector2d& uv, double u0, double u1, double v0, double v1,
                    double fp) {
  return (FilteredStep(uv.x(), u0, fp) - FilteredStep(uv.x(), u1, fp)) *
         (FilteredStep(uv.y(), v0, fp) - FilteredStep(uv.y(), v1, fp));
}

/// Glass of window (column, floor): dark, varied, some with curtains, lighter towards the top.
Color Glass(const Eigen::Vector2d& uv, double top_v, int64_t column, int64_t floor, double fp,
            uint32_t seed) {
  const double r = CellRandom(column, floor, seed);
  Color glass(0.13f, 0.16f, 0.2f);
  glass *= static_cast<float>(0.7 + 0.6 * r);
  if (r > 0.78) glass = Color(0.62f, 0.55f, 0.45f) * static_cast<float>(0.7 + r * 0.3);  // curtain
  const double reflection = std::clamp(1.0 - (top_v - uv.y()) / 1.5, 0.0, 1.0);
  return glass * static_cast<float>(0.85 + 0.35 * reflection +
                                    0.1 * Fbm(uv.x(), uv.y(), {0.6, 0.02, 0.6f}, fp, seed + 3));
}

/// A facade: wall (plaster or brick) with a window grid, a door and, for shops, shop windows.
Color Facade(const Surface& s, const Eigen::Vector2d& uv, double fp) {
  const Color wall = s.material == Material::kFacadeBrick ? Brick(uv, s.color, fp, s.seed)
                                                          : Plaster(uv, s.color, fp, s.seed);
  const double floor_h = std::max(2.5f, s.cell_v), spacing = std::max(1.8f, s.cell_u);
  const double width = s.width, height = s.height;
  const bool shop = s.variant == 1;
  const double ground_h = shop ? 1.25 * floor_h : floor_h;
  const int columns = std::max(1, static_cast<int>((width - 0.8) / spacing));
  const double margin = 0.5 * (width - columns * spacing);
  const double cu = uv.x() - margin;
  const auto column = static_cast<int64_t>(std::floor(cu / spacing));
  const double in_column = cu - column * spacing;
  const Color frame_color(0.88f, 0.87f, 0.84f);

  // A door in one column, on the street side of every building.
  const int door_column = static_cast<int>(s.seed % static_cast<uint32_t>(columns));
  const double door_u0 = margin + door_column * spacing + 0.5 * spacing - 0.55;
  const double door = RectCoverage(uv, door_u0, door_u0 + 1.1, -1.0, 2.25, fp);
  const double door_frame = RectCoverage(uv, door_u0 - 0.1, door_u0 + 1.2, -1.0, 2.35, fp);
  Color color = wall;
  if (uv.y() < ground_h) {
    if (shop) {
      const double shop_window = RectCoverage(uv, 0.5, width - 0.5, 0.4, ground_h - 1.1, fp);
      const double shop_frame = RectCoverage(uv, 0.4, width - 0.4, 0.3, ground_h - 1.0, fp);
      const Color display = Glass(uv, ground_h - 1.1,
                                  static_cast<int64_t>(std::floor(uv.x() / 1.5)), -1, fp, s.seed) *
                            (1.0f + 0.5f * Fbm(uv.x(), uv.y(), {0.8, 0.05, 0.6f}, fp, s.seed + 11));
      color = Mix(color, Color(0.2f, 0.2f, 0.22f), shop_frame - shop_window);
      color = Mix(color, display, shop_window);
    } else if (column >= 0 && column < columns && column != door_column) {
      const double win = RectCoverage({in_column, uv.y()}, 0.27 * spacing, 0.73 * spacing, 0.9,
                                      0.9 + 0.44 * floor_h, fp);
      const double frame = RectCoverage({in_column, uv.y()}, 0.27 * spacing - 0.08,
                                        0.73 * spacing + 0.08, 0.82, 0.98 + 0.44 * floor_h, fp);
      color = Mix(color, frame_color, frame - win);
      color = Mix(color, Glass(uv, 0.9 + 0.44 * floor_h, column, 0, fp, s.seed), win);
    }
    color = Mix(color, frame_color * 0.6f, door_frame - door);
    const Color wood = Color(0.35f, 0.22f, 0.13f) *
                       (1.0f + 0.15f * Fbm(uv.x(), uv.y() * 0.1, {0.3, 0.005, 0.7f}, fp, s.seed));
    return Mix(color, wood, door);
  }
  // Upper floors: a window in every column, none in the parapet.
  const double fv = uv.y() - ground_h;
  const auto floor = static_cast<int64_t>(std::floor(fv / floor_h));
  const double in_floor = fv - floor * floor_h;
  if (column < 0 || column >= columns || uv.y() > height - 0.9) return color;
  const double sill = 0.28 * floor_h, top = 0.78 * floor_h;
  const double win =
      RectCoverage({in_column, in_floor}, 0.27 * spacing, 0.73 * spacing, sill, top, fp);
  const double frame = RectCoverage({in_column, in_floor}, 0.27 * spacing - 0.08,
                                    0.73 * spacing + 0.08, sill - 0.12, top + 0.08, fp);
  color = Mix(color, frame_color, frame - win);
  return Mix(color, Glass({in_column, in_floor}, top, column, floor + 1, fp, s.seed), win);
}

Color Foliage(const Eigen::Vector2d& uv, const Color& base, double fp, uint32_t seed,
              double scale) {
  const float clusters = Fbm(uv.x(), uv.y(), {0.8 * scale, 0.015 * scale, 0.75f}, fp, seed);
  Color c = base * (0.75f + 0.6f * clusters);
  c = Mix(c, Color(0.42f, 0.5f, 0.18f), 0.3 * std::max(0.0f, clusters));      // sunlit leaves
  return Mix(c, base * 0.25f, 0.8 * std::clamp(-clusters - 0.35, 0.0, 1.0));  // gaps
}

/// A round prohibition sign (variant 0) or a blue information sign (variant 1).
Color SignFace(const Surface& s, const Eigen::Vector2d& uv, double fp) {
  const Eigen::Vector2d centre(0.5 * s.width, 0.5 * s.height);
  const Color white(0.92f, 0.92f, 0.9f), black(0.06f, 0.06f, 0.06f);
  if (s.variant == 0) {
    const double r = (uv - centre).norm() / (0.5 * s.width);
    const double rim = FilteredStep(r, 0.76, fp / (0.5 * s.width));
    Color c = Mix(white, Color(0.78f, 0.07f, 0.07f), rim);
    // Two digit-like blocks ("30").
    const Eigen::Vector2d q = (uv - centre) / (0.5 * s.width);
    double digits = 0;
    for (const double x0 : {-0.42, 0.06}) {
      const double outer = RectCoverage(q, x0, x0 + 0.36, -0.35, 0.35, fp / (0.5 * s.width));
      const double inner = RectCoverage(q, x0 + 0.1, x0 + 0.26, -0.22, 0.22, fp / (0.5 * s.width));
      digits += outer - inner;
    }
    return Mix(c, black, digits * (1 - rim));
  }
  const double border = 1 - RectCoverage(uv, 0.03, s.width - 0.03, 0.03, s.height - 0.03, fp);
  const double symbol =
      RectCoverage(uv, 0.2, 0.4, 0.15, 0.6, fp) - RectCoverage(uv, 0.27, 0.33, 0.4, 0.53, fp);
  return Mix(s.color, white, border + symbol);
}

/// A coloured board with a line of blocky "lettering" from a random 5 x 7 font.
Color ShopSign(const Surface& s, const Eigen::Vector2d& uv, double fp) {
  constexpr double kLetterM = 0.34, kDotM = kLetterM / 6;
  const bool dark = s.color.sum() < 1.2f;
  const Color ink = dark ? Color(0.95f, 0.93f, 0.85f) : Color(0.1f, 0.08f, 0.08f);
  const double line_v0 = 0.2 * s.height, line_v1 = 0.8 * s.height;
  const double area = RectCoverage(uv, 0.15, s.width - 0.15, line_v0, line_v1, fp);
  double dots = 0.45;  // the mean of the font pattern, shown where it is too fine to resolve
  const double visible = Visibility(kDotM, fp);
  if (visible > 0) {
    const double dot_v = (uv.y() - line_v0) / ((line_v1 - line_v0) / 7);
    const auto letter = static_cast<int64_t>(std::floor(uv.x() / kLetterM));
    const auto column = static_cast<int64_t>(std::floor((uv.x() - letter * kLetterM) / kDotM));
    const auto row = static_cast<int64_t>(std::floor(dot_v));
    const bool on = column < 5 && CellRandom(letter * 8 + column, row, s.seed) < 0.45;
    dots = (1 - visible) * dots + visible * (on ? 1.0 : 0.0);
  }
  const Color board = s.color * (1.0f + 0.05f * Grain(uv, fp, s.seed));
  return Mix(board, ink, area * dots);
}

Color Fence(const Surface& s, const Eigen::Vector2d& uv, double fp) {
  const double slats = FilteredPulse(uv.x(), 0.14, 0.105, fp);
  const double rails = FilteredPulse(uv.y() - 0.25, std::max(0.5, s.height - 0.6), 0.1, fp);
  const Color wood =
      s.color * (1.0f + 0.25f * Fbm(uv.x(), uv.y() * 0.08, {0.3, 0.004, 0.75f}, fp, s.seed));
  return Mix(Color(0.1f, 0.09f, 0.08f), wood, std::max(slats, rails));
}

}  // namespace

Eigen::Vector2d SurfaceCoordinates(const Surface& surface, const Vec3& point_in_model,
                                   const Vec3& normal_in_model) {
  if (surface.mapping == Mapping::kPlanar) {
    const Vec3 d = point_in_model - surface.origin.cast<double>();
    return {d.dot(surface.u_axis.cast<double>()), d.dot(surface.v_axis.cast<double>())};
  }
  const Vec3 n = normal_in_model.cwiseAbs();
  if (n.y() >= n.x() && n.y() >= n.z()) return {point_in_model.x(), point_in_model.z()};
  if (n.x() >= n.z()) return {point_in_model.z(), -point_in_model.y()};
  return {point_in_model.x(), -point_in_model.y()};
}

Shade ShadeSurface(const Surface& s, const Vec3& point_in_model, const Vec3& normal_in_model,
                   double fp) {
  const Eigen::Vector2d uv = SurfaceCoordinates(s, point_in_model, normal_in_model);
  const Color& base = s.color;
  Shade shade;
  switch (s.material) {
    case Material::kAsphalt: {
      const float patches = Fbm(uv.x(), uv.y(), {8.0, 0.5, 0.55f}, fp, s.seed);
      const float grain = Grain(uv, fp, s.seed + 1, 0.12, 0.005);
      const float stones = Fbm(uv.x(), uv.y(), {0.03, 0.006, 0.7f}, fp, s.seed + 2);
      shade.albedo = base * (1 + 0.13f * patches + 0.2f * grain + 0.25f * std::max(0.0f, stones));
      break;
    }
    case Material::kLaneMarking:
      shade.albedo = base * (0.9f + 0.1f * Grain(uv, fp, s.seed, 0.4, 0.005));
      break;
    case Material::kKerb: {
      const double joint = FilteredPulse(uv.x(), 1.0, 0.012, fp);
      shade.albedo = Mix(base * (1 + 0.14f * Grain(uv, fp, s.seed)), base * 0.45f, joint);
      break;
    }
    case Material::kPaving: {
      const double cu = std::max(0.1f, s.cell_u), cv = std::max(0.1f, s.cell_v);
      const auto iu = static_cast<int64_t>(std::floor(uv.x() / cu));
      const auto iv = static_cast<int64_t>(std::floor(uv.y() / cv));
      const double tint = (CellRandom(iu, iv, s.seed) - 0.5) * Visibility(cv, fp);
      const Color slab = base * static_cast<float>(1 + 0.22 * tint + 0.16 * Grain(uv, fp, s.seed));
      shade.albedo = Mix(slab, base * 0.5f, JointCoverage(uv.x(), uv.y(), cu, cv, 0.01, fp));
      break;
    }
    case Material::kGrass: {
      const float patches = Fbm(uv.x(), uv.y(), {4.0, 0.3, 0.55f}, fp, s.seed);
      const Color dry(0.45f, 0.44f, 0.22f);
      const Color c = Mix(base, dry, 0.35 + 0.4 * patches);
      shade.albedo = c * (1 + 0.35f * Grain(uv, fp, s.seed + 1, 0.08, 0.004));
      break;
    }
    case Material::kFacadePlaster:
    case Material::kFacadeBrick:
      shade.albedo = Facade(s, uv, fp);
      break;
    case Material::kRoof:
      shade.albedo = base * (1 + 0.2f * Grain(uv, fp, s.seed, 1.0, 0.01));
      break;
    case Material::kCarPaint: {
      const float dirt = Grain(uv, fp, s.seed, 0.05, 0.003);
      const double up = std::max(0.0, -normal_in_model.y());  // sky reflection on the roof
      shade.albedo = (base * (1 + 0.05f * dirt) + Color::Constant(0.1f * up)).cwiseMin(1.0f);
      break;
    }
    case Material::kCarWindow: {
      const float reflection = Fbm(uv.x(), uv.y(), {1.2, 0.02, 0.6f}, fp, s.seed);
      const Color glass = Color(0.1f, 0.12f, 0.15f) * (1.1f + 0.5f * reflection);
      double pane = RectCoverage(uv, 0.1, s.width - 0.1, 0.05, s.height - 0.06, fp);
      if (s.variant == 1)
        pane -= RectCoverage(uv, 0.5 * s.width - 0.07, 0.5 * s.width + 0.07, 0, s.height, fp);
      shade.albedo = Mix(base * (1 + 0.05f * Grain(uv, fp, s.seed, 0.05, 0.003)), glass, pane);
      break;
    }
    case Material::kTyre:
    case Material::kMetal:
    case Material::kSkin:
      shade.albedo = base * (1 + 0.12f * Grain(uv, fp, s.seed, 0.08, 0.003));
      break;
    case Material::kCloth:
      shade.albedo = base * (1 + 0.18f * Grain(uv, fp, s.seed, 0.2, 0.004));
      break;
    case Material::kLight:
      shade.albedo = base;
      shade.emissive = true;
      break;
    case Material::kBark:
      shade.albedo =
          base * (1 + 0.35f * Fbm(uv.x(), uv.y() * 0.12, {0.2, 0.004, 0.8f}, fp, s.seed));
      break;
    case Material::kFoliage:
      shade.albedo = Foliage(uv, base, fp, s.seed, 1.0);
      break;
    case Material::kHedge:
      shade.albedo = Foliage(uv, base, fp, s.seed, 0.5);
      break;
    case Material::kSignFace:
      shade.albedo = SignFace(s, uv, fp);
      break;
    case Material::kShopSign:
      shade.albedo = ShopSign(s, uv, fp);
      break;
    case Material::kBrickWall:
      shade.albedo = Brick(uv, base, fp, s.seed);
      break;
    case Material::kFence:
      shade.albedo = Fence(s, uv, fp);
      break;
  }
  shade.albedo = shade.albedo.cwiseMax(0.0f).cwiseMin(1.0f);
  return shade;
}

Eigen::Vector3f SkyColor(const Vec3& ray_in_world, double pixel_angle_rad) {
  const double elevation = -ray_in_world.y();
  const Color horizon(0.84f, 0.87f, 0.91f), zenith(0.36f, 0.55f, 0.86f);
  if (elevation <= 0.0) return horizon * 0.92f;
  Color sky = Mix(horizon, zenith, std::pow(std::min(1.0, elevation / 0.45), 0.7));
  // Clouds on a plane 1 km up; their footprint grows towards the horizon.
  constexpr double kCloudHeightM = 1000;
  const double distance = kCloudHeightM / std::max(elevation, 0.02);
  const double footprint = distance * pixel_angle_rad / std::max(elevation, 0.02);
  const double u = ray_in_world.x() * distance, v = ray_in_world.z() * distance;
  const float cloud = Fbm(u, v, {3000, 40, 0.55f}, footprint, 0xC10D);
  const double cover = std::clamp((cloud - 0.05) * 2.2, 0.0, 0.85);
  return Mix(sky, Color(0.95f, 0.95f, 0.96f), cover);
}

float Irradiance(const Lighting& lighting, const Vec3& normal_in_world) {
  const double up = 0.5 * (1 - normal_in_world.y());  // 1 facing up, 0 facing down
  const double ambient = lighting.ambient_down + (lighting.ambient_up - lighting.ambient_down) * up;
  const double sun = std::max(0.0, normal_in_world.dot(lighting.to_sun_in_world));
  return static_cast<float>(ambient + lighting.sun * sun);
}

}  // namespace semap::synth
