#pragma once
// Viewpoint-independent appearance: the albedo of every material as a function of the surface
// point (so that the left and right image agree), band-limited by the pixel footprint; the sky;
// Lambertian lighting with a fixed sun and a hemispheric ambient term.

#include <Eigen/Core>

#include "core/pose.h"
#include "synth/model.h"

namespace semap::synth {

struct Shade {
  Eigen::Vector3f albedo{0, 0, 0};  ///< RGB in [0, 1]
  bool emissive = false;            ///< lights: shown as is, not lit
};

/// The surface coordinates (u, v) in metres of a point on `surface` (see Mapping).
Eigen::Vector2d SurfaceCoordinates(const Surface& surface, const Vec3& point_in_model,
                                   const Vec3& normal_in_model);

/// Albedo of `surface` at a point with unit normal (both in the model frame), filtered for a
/// pixel footprint of `footprint_m` metres on the surface.
Shade ShadeSurface(const Surface& surface, const Vec3& point_in_model, const Vec3& normal_in_model,
                   double footprint_m);

/// The sky (gradient and clouds) in unit world direction `ray_in_world`; `pixel_angle_rad` is
/// the angle one pixel subtends (band limit of the clouds).
Eigen::Vector3f SkyColor(const Vec3& ray_in_world, double pixel_angle_rad);

/// Fixed sun and sky light.
struct Lighting {
  Vec3 to_sun_in_world = Vec3(-0.45, -0.8, 0.4).normalized();  ///< y down: the sun is up
  float sun = 0.62f;             ///< direct light on a surface facing the sun
  float ambient_up = 0.55f;      ///< sky light on an upward surface
  float ambient_down = 0.3f;     ///< light on a downward surface (bounced)
  double haze_distance_m = 700;  ///< aerial perspective: 63% haze at this distance
};

/// Light falling on a surface with unit normal `normal_in_world` (facing the viewer).
float Irradiance(const Lighting& lighting, const Vec3& normal_in_world);

}  // namespace semap::synth
