#include "ui/workspace/view_camera.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <utility>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/json_fields.h"

namespace semap::ui {

namespace {

Vec3 ReadVec3(const nlohmann::json& j, const char* key, const std::string& source) {
  const auto it = j.find(key);
  if (it == j.end()) throw Error(source, std::string("missing \"") + key + "\"");
  if (!it->is_array() || it->size() != 3) {
    throw Error(source, std::string("\"") + key + "\" must be an array of 3 numbers");
  }
  Vec3 v;
  for (int i = 0; i < 3; ++i) {
    if (!(*it)[i].is_number()) {
      throw Error(source, std::string("\"") + key + "\" must be an array of 3 numbers");
    }
    v[i] = (*it)[i].get<double>();
  }
  return v;
}

}  // namespace

void ViewCamera::Check(const std::string& source) const {
  if (!position.allFinite() || !focal_point.allFinite() || !view_up.allFinite()) {
    throw Error(source, "camera coordinates must be finite");
  }
  const Vec3 direction = focal_point - position;
  if (direction.norm() < 1e-9) throw Error(source, "position and focal_point coincide");
  if (view_up.norm() < 1e-9 || direction.normalized().cross(view_up.normalized()).norm() < 1e-6) {
    throw Error(source, "view_up is zero or parallel to the viewing direction");
  }
  if (!(view_angle_deg > 0 && view_angle_deg < 180)) {
    throw Error(source, "view_angle_deg must be in (0, 180)");
  }
  if (!(parallel_scale_m >= 0 && std::isfinite(parallel_scale_m))) {
    throw Error(source, "parallel_scale_m must be 0 (perspective) or positive");
  }
}

std::string ViewCameraToJson(const ViewCamera& camera) {
  const auto array = [](const Vec3& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
  nlohmann::json j = {
      {"format", "semap-camera"},           {"version", 1},
      {"position", array(camera.position)}, {"focal_point", array(camera.focal_point)},
      {"view_up", array(camera.view_up)},   {"view_angle_deg", camera.view_angle_deg}};
  if (camera.parallel_scale_m > 0) j["parallel_scale_m"] = camera.parallel_scale_m;
  return j.dump(2) + "\n";
}

ViewCamera ViewCameraFromJson(const std::string& text, const std::string& source) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range for a number
    throw Error(source, std::string("not valid JSON: ") + e.what());
  }
  if (!json::Has(j, "format", "semap-camera")) {
    throw Error(source, "not a camera file (expected \"format\": \"semap-camera\")");
  }
  if (!json::Has(j, "version", 1)) {
    throw Error(source, "camera file version " + j.value("version", nlohmann::json()).dump() +
                            " is not supported (expected 1)");
  }
  ViewCamera camera;
  camera.position = ReadVec3(j, "position", source);
  camera.focal_point = ReadVec3(j, "focal_point", source);
  camera.view_up = ReadVec3(j, "view_up", source);
  if (j.contains("view_angle_deg")) {
    if (!j["view_angle_deg"].is_number())
      throw Error(source, "\"view_angle_deg\" must be a number");
    camera.view_angle_deg = j["view_angle_deg"].get<double>();
  }
  if (j.contains("parallel_scale_m")) {
    if (!j["parallel_scale_m"].is_number()) {
      throw Error(source, "\"parallel_scale_m\" must be a number");
    }
    camera.parallel_scale_m = j["parallel_scale_m"].get<double>();
  }
  camera.Check(source);
  return camera;
}

ViewCamera ReadViewCamera(const std::filesystem::path& path) {
  return ViewCameraFromJson(ReadFileBytes(path), path.string());
}

void WriteViewCamera(const std::filesystem::path& path, const ViewCamera& camera) {
  WriteTextFileAtomically(path, ViewCameraToJson(camera));
}

ViewCamera ChaseCamera(const Pose& world_from_cam, double behind_m, double above_m) {
  const Vec3 centre = world_from_cam.translation();
  const Vec3 forward = world_from_cam.linear().col(2);
  const Vec3 down = world_from_cam.linear().col(1);
  ViewCamera camera;
  camera.position = centre - behind_m * forward - above_m * down;
  camera.focal_point = centre + 2 * behind_m * forward;
  camera.view_up = -down;
  camera.view_angle_deg = 50;
  return camera;
}

ViewCamera FirstPersonCamera(const Pose& world_from_cam, const PinholeCamera& intrinsics) {
  ViewCamera camera;
  camera.position = world_from_cam.translation();
  camera.focal_point = camera.position + 10 * world_from_cam.linear().col(2);
  camera.view_up = -world_from_cam.linear().col(1);
  camera.view_angle_deg = 2 * std::atan2(0.5 * intrinsics.height, intrinsics.fy) * 180 / M_PI;
  return camera;
}

std::pair<PinholeCamera, Pose> PinholeOfView(const ViewCamera& camera, int width, int height) {
  if (camera.parallel_scale_m > 0) throw Error("an orthographic view has no pinhole camera");
  if (width <= 0 || height <= 0) throw Error("the view has no pixels");
  PinholeCamera pinhole;
  pinhole.width = width;
  pinhole.height = height;
  pinhole.fy = 0.5 * height / std::tan(0.5 * camera.view_angle_deg * M_PI / 180);
  pinhole.fx = pinhole.fy;
  pinhole.cx = 0.5 * (width - 1);
  pinhole.cy = 0.5 * (height - 1);
  const Vec3 forward = (camera.focal_point - camera.position).normalized();
  const Vec3 right = forward.cross(camera.view_up).normalized();
  const Vec3 down = forward.cross(right);
  Pose world_from_cam = Pose::Identity();
  world_from_cam.linear().col(0) = right;
  world_from_cam.linear().col(1) = down;
  world_from_cam.linear().col(2) = forward;
  world_from_cam.translation() = camera.position;
  return {pinhole, world_from_cam};
}

ViewCamera TopDownCamera(double x, double z, double ground_y, double half_height_m) {
  ViewCamera camera;
  camera.focal_point = Vec3(x, ground_y, z);
  camera.position = Vec3(x, ground_y - 500, z);  // above everything a street holds
  camera.view_up = Vec3(0, 0, 1);
  camera.parallel_scale_m = half_height_m;
  return camera;
}

std::vector<int> CameraPathFrames(int num_frames, int step) {
  if (step < 1) throw Error("--step must be at least 1, got " + std::to_string(step));
  std::vector<int> frames;
  for (int i = 0; i < num_frames; i += step) frames.push_back(i);
  return frames;
}

ViewCamera Turntable(const ViewCamera& camera, double azimuth_deg, double elevation_deg,
                     const Vec3& up) {
  const Vec3 u = up.normalized();
  const Vec3 offset = camera.position - camera.focal_point;
  const double distance = offset.norm();
  if (distance < 1e-9) return camera;
  // Spherical about `up`: polar angle from up (0: straight above) and the horizontal heading.
  const double polar = std::acos(std::clamp(offset.normalized().dot(u), -1.0, 1.0));
  Vec3 horizontal = offset - offset.dot(u) * u;
  if (horizontal.norm() < 1e-9) {
    // Straight above or below: the heading comes from the view's up.
    horizontal = -(camera.view_up - camera.view_up.dot(u) * u);
    if (horizontal.norm() < 1e-9) horizontal = u.unitOrthogonal();
  }
  horizontal.normalize();
  constexpr double kDeg = M_PI / 180;
  const double limit = 5 * kDeg;
  // Looking down more is a smaller polar angle.
  const double new_polar = std::clamp(polar - elevation_deg * kDeg, limit, M_PI - limit);
  const Vec3 heading = Eigen::AngleAxisd(azimuth_deg * kDeg, u) * horizontal;
  ViewCamera out = camera;
  out.position =
      camera.focal_point + distance * (std::cos(new_polar) * u + std::sin(new_polar) * heading);
  const Vec3 forward = (camera.focal_point - out.position).normalized();
  out.view_up = (u - u.dot(forward) * forward).normalized();
  return out;
}

ViewCamera LookAround(const ViewCamera& camera, double azimuth_deg, double elevation_deg,
                      const Vec3& up) {
  // The turntable of the camera seen from its focal point: the focal point swings about the
  // eye. Raising the swapped camera's "position" is looking up.
  ViewCamera swapped = camera;
  std::swap(swapped.position, swapped.focal_point);
  const ViewCamera turned = Turntable(swapped, azimuth_deg, elevation_deg, up);
  ViewCamera out = camera;
  out.focal_point = turned.position;
  out.view_up = turned.view_up;  // the same for either viewing direction
  return out;
}

ViewCamera Fly(const ViewCamera& camera, double forward_m, double right_m, double up_m,
               const Vec3& up) {
  const Vec3 forward = (camera.focal_point - camera.position).normalized();
  const Vec3 right = forward.cross(camera.view_up).normalized();
  const Vec3 move = forward_m * forward + right_m * right + up_m * up.normalized();
  if (!move.allFinite()) return camera;
  ViewCamera out = camera;
  out.position += move;
  out.focal_point += move;
  return out;
}

double FlyStep(const ViewCamera& camera) {
  return std::clamp(0.1 * (camera.focal_point - camera.position).norm(), 0.2, 20.0);
}

}  // namespace semap::ui
