#include "synth/renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <utility>

#include "core/error.h"
#include "synth/random.h"
#include "synth/raster.h"

namespace semap::synth {
namespace {

constexpr int kBandRows = 16;

/// True when the box [lo, hi] (model frame) may be seen within max_distance_m.
bool MayBeVisible(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Pose& cam_from_model,
                  const PinholeCamera& camera, double near_m, double max_distance_m) {
  const Vec3 eye_in_model = cam_from_model.inverse().translation();
  const Vec3 nearest = eye_in_model.cwiseMax(lo).cwiseMin(hi);
  if ((nearest - eye_in_model).norm() > max_distance_m) return false;
  // Outside one of the frustum's planes with all eight corners?
  const std::array<std::pair<Vec3, double>, 5> planes = {{
      {Vec3(0, 0, 1), near_m},
      {Vec3(camera.fx, 0, camera.cx + 0.5), 0.0},
      {Vec3(-camera.fx, 0, camera.width - 0.5 - camera.cx), 0.0},
      {Vec3(0, camera.fy, camera.cy + 0.5), 0.0},
      {Vec3(0, -camera.fy, camera.height - 0.5 - camera.cy), 0.0},
  }};
  std::array<Vec3, 8> corners;
  for (int k = 0; k < 8; ++k) {
    corners[k] = cam_from_model *
                 Vec3(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z());
  }
  for (const auto& [w, offset] : planes) {
    bool all_outside = true;
    for (const Vec3& c : corners) all_outside = all_outside && w.dot(c) < offset;
    if (all_outside) return false;
  }
  return true;
}

std::vector<Eigen::Vector3f> FaceNormals(const TriangleMesh& mesh) {
  std::vector<Eigen::Vector3f> normals(mesh.num_faces());
  for (size_t f = 0; f < mesh.num_faces(); ++f) {
    const auto& face = mesh.faces[f];
    const Eigen::Vector3f n = (mesh.vertices[face[1]] - mesh.vertices[face[0]])
                                  .cross(mesh.vertices[face[2]] - mesh.vertices[face[0]]);
    normals[f] = n.norm() > 0 ? Eigen::Vector3f(n.normalized()) : Eigen::Vector3f(0, -1, 0);
  }
  return normals;
}

/// The samples of a pixel: the centre (ground truth) first, then the colour samples.
struct SamplePattern {
  std::vector<SampleOffset> offsets;  ///< [0] is the pixel centre
  std::vector<int> color;             ///< the s x s colour samples, indices into offsets
  int32_t radius = 0;                 ///< largest |offset| per axis
};

/// s x s samples on a sheared (rotated) grid: sample (i, j) lies in cell (i, j) of the regular
/// s x s grid of the pixel, and the s^2 samples take s^2 distinct columns and rows, so a near
/// vertical or horizontal edge is resolved to 1/s^2 of a pixel, not 1/s. For s = 2 this is the
/// rotated-grid pattern (offsets +-1/8, +-3/8 pixel). Odd s include the centre.
SamplePattern MakeSamplePattern(int s) {
  SamplePattern pattern;
  pattern.offsets.push_back({0, 0});
  for (int i = 0; i < s; ++i) {
    for (int j = 0; j < s; ++j) {
      const double x = (i + (j + 0.5) / s) / s - 0.5;
      const double y = (j + (s - 1 - i + 0.5) / s) / s - 0.5;
      const SampleOffset offset{static_cast<int32_t>(std::lround(x * kSubpixel)),
                                static_cast<int32_t>(std::lround(y * kSubpixel))};
      if (offset.x == 0 && offset.y == 0) {
        pattern.color.push_back(0);
        continue;
      }
      pattern.color.push_back(static_cast<int>(pattern.offsets.size()));
      pattern.offsets.push_back(offset);
      pattern.radius = std::max({pattern.radius, std::abs(offset.x), std::abs(offset.y)});
    }
  }
  return pattern;
}

uint8_t Quantize(float value, double noise) {
  return static_cast<uint8_t>(std::clamp(std::lround(value * 255.0 + noise), 0L, 255L));
}

}  // namespace

struct Renderer::Primitive {
  int32_t model = 0;
  uint32_t face = 0;
  CameraPlane plane;  ///< unit normal
};

Renderer::Renderer(const World& world, RenderOptions options) : world_(world), options_(options) {
  SEMAP_CHECK(options.chunk_m > 0 && options.near_m > 0 && options.max_distance_m > 0 &&
              options.samples_per_axis >= 1 && options.samples_per_axis <= kMaxSamplesPerAxis);
  for (int m = 0; m < num_models(); ++m) face_normals_.push_back(FaceNormals(ModelAt(m).mesh));
  const TriangleMesh& mesh = world.static_model.mesh;
  std::map<std::pair<int64_t, int64_t>, Chunk> grid;  // ordered: deterministic chunk order
  for (size_t f = 0; f < mesh.num_faces(); ++f) {
    const auto& face = mesh.faces[f];
    const Eigen::Vector3f centroid =
        (mesh.vertices[face[0]] + mesh.vertices[face[1]] + mesh.vertices[face[2]]) / 3.0f;
    const std::pair<int64_t, int64_t> key(std::floor(centroid.x() / options.chunk_m),
                                          std::floor(centroid.z() / options.chunk_m));
    auto [it, inserted] = grid.try_emplace(key);
    Chunk& chunk = it->second;
    if (inserted) {
      chunk.lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
      chunk.hi = -chunk.lo;
    }
    for (int k = 0; k < 3; ++k) {
      chunk.lo = chunk.lo.cwiseMin(mesh.vertices[face[k]].cast<double>());
      chunk.hi = chunk.hi.cwiseMax(mesh.vertices[face[k]].cast<double>());
    }
    chunk.faces.push_back(static_cast<uint32_t>(f));
  }
  for (auto& [key, chunk] : grid) chunks_.push_back(std::move(chunk));
  for (int m = 1; m < num_models(); ++m) {  // one chunk per moving vehicle or placed object
    const TriangleMesh& car = ModelAt(m).mesh;
    Chunk chunk;
    chunk.model = m;
    chunk.lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
    chunk.hi = -chunk.lo;
    for (const auto& p : car.vertices) {
      chunk.lo = chunk.lo.cwiseMin(p.cast<double>());
      chunk.hi = chunk.hi.cwiseMax(p.cast<double>());
    }
    for (size_t f = 0; f < car.num_faces(); ++f) chunk.faces.push_back(static_cast<uint32_t>(f));
    if (!chunk.faces.empty()) chunks_.push_back(std::move(chunk));
  }
}

int Renderer::num_models() const {
  return static_cast<int>(1 + world_.moving_vehicles.size() + world_.objects.size());
}

const Model& Renderer::ModelAt(int model) const {
  if (model == 0) return world_.static_model;
  const auto moving = static_cast<int>(world_.moving_vehicles.size());
  return model <= moving ? world_.moving_vehicles[model - 1].model
                         : world_.objects[model - 1 - moving].model;
}

RenderedView Renderer::Render(const PinholeCamera& camera, const Pose& world_from_cam,
                              const ViewSettings& settings) const {
  camera.Check("synthetic camera");
  const int width = camera.width, height = camera.height;
  const Pose cam_from_world = world_from_cam.inverse();
  std::vector<Pose> cam_from_model = {cam_from_world};
  for (const MovingVehicle& vehicle : world_.moving_vehicles) {
    cam_from_model.push_back(cam_from_world * vehicle.WorldFromVehicle(settings.time_s));
  }
  for (const PlacedObject& object : world_.objects) {
    cam_from_model.push_back(cam_from_world * object.world_from_object);
  }

  const SamplePattern pattern = MakeSamplePattern(options_.samples_per_axis);
  const size_t stride = pattern.offsets.size();

  // Culling, then triangle setup per visible chunk (in parallel, concatenated in chunk order).
  std::vector<const Chunk*> visible;
  for (const Chunk& chunk : chunks_) {
    if (MayBeVisible(chunk.lo, chunk.hi, cam_from_model[chunk.model], camera, options_.near_m,
                     options_.max_distance_m)) {
      visible.push_back(&chunk);
    }
  }
  std::vector<std::vector<Primitive>> chunk_primitives(visible.size());
  std::vector<std::vector<ScreenTriangle>> chunk_triangles(visible.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (size_t c = 0; c < visible.size(); ++c) {
    const Chunk& chunk = *visible[c];
    const TriangleMesh& mesh = ModelAt(chunk.model).mesh;
    const Pose& transform = cam_from_model[chunk.model];
    const Mat3 rotation = transform.linear();
    auto& primitives = chunk_primitives[c];
    auto& triangles = chunk_triangles[c];
    for (const uint32_t f : chunk.faces) {
      const auto& face = mesh.faces[f];
      const std::array<Vec3, 3> tri = {transform * mesh.vertices[face[0]].cast<double>(),
                                       transform * mesh.vertices[face[1]].cast<double>(),
                                       transform * mesh.vertices[face[2]].cast<double>()};
      if (tri[0].z() < options_.near_m && tri[1].z() < options_.near_m &&
          tri[2].z() < options_.near_m) {
        continue;
      }
      const Vec3 normal = rotation * face_normals_[chunk.model][f].cast<double>();
      const double d = normal.dot(tri[0]);
      if (d >= 0) continue;  // seen from behind or edge-on: closed solids show their front
      const size_t before = triangles.size();
      ClipAndProject(tri, {normal, d}, camera, options_.near_m,
                     static_cast<int32_t>(primitives.size()), pattern.radius, &triangles);
      if (triangles.size() != before) primitives.push_back({chunk.model, f, {normal, d}});
    }
  }
  std::vector<Primitive> primitives;
  std::vector<ScreenTriangle> triangles;
  for (size_t c = 0; c < visible.size(); ++c) {
    const auto offset = static_cast<int32_t>(primitives.size());
    primitives.insert(primitives.end(), chunk_primitives[c].begin(), chunk_primitives[c].end());
    for (ScreenTriangle t : chunk_triangles[c]) {
      t.primitive += offset;
      triangles.push_back(t);
    }
  }

  // Scan conversion in bands of rows.
  const int bands = (height + kBandRows - 1) / kBandRows;
  std::vector<std::vector<int>> bins(bands);
  for (size_t t = 0; t < triangles.size(); ++t) {
    for (int b = triangles[t].y_min / kBandRows; b <= triangles[t].y_max / kBandRows; ++b) {
      bins[b].push_back(static_cast<int>(t));
    }
  }
  std::vector<float> inv_z(static_cast<size_t>(width) * height * stride, 0.0f);
  std::vector<int32_t> hit(static_cast<size_t>(width) * height * stride, -1);
#pragma omp parallel for schedule(dynamic, 1)
  for (int b = 0; b < bands; ++b) {
    RasterizeRows(triangles, bins[b], pattern.offsets, b * kBandRows,
                  std::min(height, (b + 1) * kBandRows), width, inv_z.data(), hit.data());
  }

  // Deferred shading.
  RenderedView view;
  view.color.create(height, width, CV_8UC3);
  if (settings.ground_truth) {
    view.labels.create(height, width, CV_8UC1);
    view.instances.create(height, width, CV_16UC1);
    view.depth.create(height, width, CV_32FC1);
  }
  const Lighting& lighting = options_.lighting;
  const Eigen::Vector3f haze(0.8f, 0.83f, 0.87f);
  const Mat3 world_from_cam_rotation = world_from_cam.linear();
  std::vector<Pose> model_from_cam;
  for (const Pose& p : cam_from_model) model_from_cam.push_back(p.inverse());
  // The linear colour of primitive `id` (-1: sky) at the ray through (u, v) pixels, its
  // texture band-limited for a footprint of `scale` pixels; the ground truth if asked for.
  struct Sample {
    float depth = 0;
    uint8_t label = 0;
    uint16_t instance = 0;
  };
  const auto shade = [&](int32_t id, double u, double v, double scale, Sample* truth) {
    const Vec3 ray((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1.0);
    const double ray_length = ray.norm();
    if (id < 0) {
      if (truth != nullptr) *truth = {0.0f, world_.sky_label, 0};
      return SkyColor(world_from_cam_rotation * ray / ray_length, scale / camera.fx);
    }
    const Primitive& p = primitives[id];
    const Model& model = ModelAt(p.model);
    const double facing = p.plane.normal.dot(ray);
    const double z = p.plane.d / facing;
    const Vec3 point_in_model = model_from_cam[p.model] * (z * ray);
    const double cosine = std::abs(facing) / ray_length;
    const double footprint = scale * z * ray_length / camera.fx / std::sqrt(std::max(cosine, 0.05));
    const Shade surface = ShadeSurface(model.surfaces[model.face_surfaces[p.face]], point_in_model,
                                       face_normals_[p.model][p.face].cast<double>(), footprint);
    const Vec3 normal_in_world =
        world_from_cam_rotation * (facing > 0 ? Vec3(-p.plane.normal) : p.plane.normal);
    const float light = surface.emissive ? 1.0f : Irradiance(lighting, normal_in_world);
    const double haze_weight = 1.0 - std::exp(-z * ray_length / lighting.haze_distance_m);
    if (truth != nullptr) {
      *truth = {static_cast<float>(z), model.mesh.face_labels[p.face],
                static_cast<uint16_t>(model.mesh.face_instances[p.face])};
    }
    return Eigen::Vector3f(surface.albedo * light * static_cast<float>(1 - haze_weight) +
                           haze * static_cast<float>(haze_weight));
  };
  const int num_color = static_cast<int>(pattern.color.size());
  const bool per_sample = options_.shade_every_sample;
  const double sample_scale = 1.0 / options_.samples_per_axis;
#pragma omp parallel for schedule(dynamic, 4)
  for (int v = 0; v < height; ++v) {
    auto* color = view.color.ptr<cv::Vec3b>(v);
    for (int u = 0; u < width; ++u) {
      const size_t index = static_cast<size_t>(v) * width + u;
      const int32_t* ids = hit.data() + index * stride;
      Sample truth;
      Eigen::Vector3f rgb = Eigen::Vector3f::Zero();
      if (num_color == 1) {
        rgb = shade(ids[0], u, v, 1.0, &truth);
      } else if (per_sample) {
        if (settings.ground_truth) shade(ids[0], u, v, 1.0, &truth);
        for (const int k : pattern.color) {
          const SampleOffset& o = pattern.offsets[k];
          rgb += shade(ids[k], u + static_cast<double>(o.x) / kSubpixel,
                       v + static_cast<double>(o.y) / kSubpixel, sample_scale, nullptr);
        }
        rgb /= static_cast<float>(num_color);
      } else {
        // Coverage per sample, shading once per primitive in the pixel.
        std::array<int32_t, kMaxSamplesPerAxis * kMaxSamplesPerAxis> distinct;
        std::array<int, kMaxSamplesPerAxis * kMaxSamplesPerAxis> count;
        std::array<int64_t, kMaxSamplesPerAxis * kMaxSamplesPerAxis> sum_x, sum_y;
        int m = 0;
        for (const int k : pattern.color) {
          int j = 0;
          while (j < m && distinct[j] != ids[k]) ++j;
          if (j == m) {
            distinct[m] = ids[k];
            count[m] = 0;
            sum_x[m] = sum_y[m] = 0;
            ++m;
          }
          ++count[j];
          sum_x[j] += pattern.offsets[k].x;
          sum_y[j] += pattern.offsets[k].y;
        }
        bool centre_shaded = false;
        for (int j = 0; j < m; ++j) {
          const float weight = static_cast<float>(count[j]) / num_color;
          if (distinct[j] == ids[0]) {
            rgb += weight * shade(ids[0], u, v, 1.0, &truth);
            centre_shaded = true;
          } else {
            const double du = static_cast<double>(sum_x[j]) / (count[j] * kSubpixel);
            const double dv = static_cast<double>(sum_y[j]) / (count[j] * kSubpixel);
            rgb += weight * shade(distinct[j], u + du, v + dv, 1.0, nullptr);
          }
        }
        if (!centre_shaded && settings.ground_truth) shade(ids[0], u, v, 1.0, &truth);
      }
      rgb *= static_cast<float>(settings.exposure_gain);
      cv::Vec3b& out = color[u];
      for (int ch = 0; ch < 3; ++ch) {
        const double noise = settings.noise_sigma > 0
                                 ? settings.noise_sigma *
                                       HashGaussian(HashCombine(settings.noise_key, index * 3 + ch))
                                 : 0.0;
        out[2 - ch] = Quantize(rgb[ch], noise);  // RGB -> BGR
      }
      if (settings.ground_truth) {
        view.labels.ptr<uint8_t>(v)[u] = truth.label;
        view.instances.ptr<uint16_t>(v)[u] = truth.instance;
        view.depth.ptr<float>(v)[u] = truth.depth;
      }
    }
  }
  return view;
}

}  // namespace semap::synth
