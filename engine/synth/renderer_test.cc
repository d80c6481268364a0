#include "synth/renderer.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <vector>

#include "core/error.h"
#include "synth/drive.h"
#include "synth/world.h"

namespace semap::synth {
namespace {

/// The KITTI camera scaled to `width` pixels.
PinholeCamera ScaledKittiCamera(int width) {
  const double scale = width / 1241.0;
  PinholeCamera camera;
  camera.fx = camera.fy = 718.856 * scale;
  camera.cx = 607.1928 * scale;
  camera.cy = 185.2157 * scale;
  camera.width = width;
  camera.height = static_cast<int>(std::lround(376 * scale));
  return camera;
}

const World& TestWorld() {
  static const World world = [] {
    WorldOptions options;
    options.seed = 11;
    options.moving_vehicles = true;
    return BuildWorld(options, GenerateDrive(40, 0.8, 11, options.Layout()));
  }();
  return world;
}

/// Nearest hit distance t along origin + t dir over all faces (Moller-Trumbore, two-sided).
double CastRay(const TriangleMesh& mesh, const Vec3& origin, const Vec3& dir) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& face : mesh.faces) {
    const Vec3 a = mesh.vertices[face[0]].cast<double>();
    const Vec3 e1 = mesh.vertices[face[1]].cast<double>() - a;
    const Vec3 e2 = mesh.vertices[face[2]].cast<double>() - a;
    const Vec3 p = dir.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-14) continue;
    const Vec3 s = origin - a;
    const double u = s.dot(p) / det;
    if (u < 0 || u > 1) continue;
    const Vec3 q = s.cross(e1);
    const double v = dir.dot(q) / det;
    if (v < 0 || u + v > 1) continue;
    const double t = e2.dot(q) / det;
    if (t > 1e-6 && t < best) best = t;
  }
  return best;
}

double Percentile(std::vector<double> values, double fraction) {
  SEMAP_CHECK(!values.empty());
  const size_t k = static_cast<size_t>(fraction * (values.size() - 1));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

TEST(Renderer, DepthAgreesWithRayCastingTheWorldMesh) {
  const World& world = TestWorld();
  RenderOptions options;
  options.max_distance_m = 1e4;  // the ray caster sees everything
  const Renderer renderer(world, options);
  const PinholeCamera camera = ScaledKittiCamera(310);
  const Pose world_from_cam = world.world_from_cam[20];
  const TriangleMesh scene = world.SceneMesh();
  ViewSettings settings;
  settings.time_s = 1e4;  // the moving vehicles have reached the end of their lane, far behind
  const RenderedView view = renderer.Render(camera, world_from_cam, settings);
  int agree = 0, total = 0, sky_agree = 0, sky_total = 0;
  for (int v = 1; v < camera.height; v += 4) {
    for (int u = 2; u < camera.width; u += 7) {
      const Vec3 ray_in_cam((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1.0);
      const double t =
          CastRay(scene, world_from_cam.translation(), world_from_cam.linear() * ray_in_cam);
      const float depth = view.depth.at<float>(v, u);
      if (!std::isfinite(t)) {
        ++sky_total;
        sky_agree += depth == 0.0f;
        continue;
      }
      ++total;
      // Depth along the optical axis = t for a ray with unit z.
      agree += std::abs(depth - t) <= 1e-4 * t + 1e-5;
    }
  }
  ASSERT_GT(total, 1000);
  ASSERT_GT(sky_total, 5);
  // Disagreements only where a sample falls within float rounding of an edge between two
  // surfaces at different depths; measured 99.9 % agreement.
  EXPECT_GT(agree, 0.995 * total) << agree << " of " << total;
  EXPECT_EQ(sky_agree, sky_total);
}

TEST(Renderer, GroundTruthDisparityMapsLeftOntoMatchingRightColours) {
  const World& world = TestWorld();
  const Renderer renderer(world);
  const PinholeCamera camera = ScaledKittiCamera(620);
  const double baseline = 0.54;
  ViewSettings settings;  // no noise, fixed exposure
  settings.time_s = 1.0;
  for (const int frame : {0, 30}) {
    const Pose world_from_left = world.world_from_cam[frame];
    Pose left_from_right = Pose::Identity();
    left_from_right.translation().x() = baseline;
    const RenderedView left = renderer.Render(camera, world_from_left, settings);
    const RenderedView right = renderer.Render(camera, world_from_left * left_from_right, settings);
    std::vector<double> differences;
    for (int v = 0; v < camera.height; ++v) {
      for (int u = 0; u < camera.width; ++u) {
        const float z = left.depth.at<float>(v, u);
        if (z <= 0) continue;
        const double ur = u - camera.fx * baseline / z;
        const int u0 = static_cast<int>(std::floor(ur));
        if (u0 < 0 || u0 + 1 >= camera.width) continue;
        // Skip pixels occluded in the right view.
        const double zr = right.depth.at<float>(v, static_cast<int>(std::lround(ur)));
        if (std::abs(zr - z) > 0.01 * z) continue;
        const double f = ur - u0;
        double difference = 0;
        for (int c = 0; c < 3; ++c) {
          const double interpolated = (1 - f) * right.color.at<cv::Vec3b>(v, u0)[c] +
                                      f * right.color.at<cv::Vec3b>(v, u0 + 1)[c];
          difference += std::abs(interpolated - left.color.at<cv::Vec3b>(v, u)[c]) / 3;
        }
        differences.push_back(difference);
      }
    }
    ASSERT_GT(differences.size(), 100000u);
    const double median = Percentile(differences, 0.5), p90 = Percentile(differences, 0.9);
    // Textures are functions of the surface point and band-limited by the footprint, so the
    // residual is the linear-interpolation error of texture between pixel centres (and
    // quantisation), plus anti-aliased edge pixels, whose blend of two surfaces differs
    // between the views. Measured at 620 x 188 with the default 2 x 2 samples: median 0.10 /
    // 0.02, 90th percentile 3.17 / 0.73 grey levels (frames 0 / 30; 0.07 / 0.00 and 2.35 /
    // 0.65 with one sample per pixel); the bounds leave a margin of 1.5x or more.
    EXPECT_LT(median, 1.0) << "frame " << frame;
    EXPECT_LT(p90, 5.0) << "frame " << frame;
  }
}

TEST(Renderer, OutputDoesNotDependOnTheThreadCount) {
  const World& world = TestWorld();
  RenderOptions options;
  for (const bool every_sample : {false, true}) {
    options.shade_every_sample = every_sample;
    const Renderer renderer(world, options);
    const PinholeCamera camera = ScaledKittiCamera(400);
    ViewSettings settings;
    settings.noise_sigma = 2;
    settings.noise_key = 99;
    settings.time_s = 2.0;
    const int threads = omp_get_max_threads();
    omp_set_num_threads(1);
    const RenderedView one = renderer.Render(camera, world.world_from_cam[5], settings);
    omp_set_num_threads(std::max(2, threads));
    const RenderedView many = renderer.Render(camera, world.world_from_cam[5], settings);
    omp_set_num_threads(threads);
    EXPECT_EQ(cv::norm(one.color, many.color, cv::NORM_INF), 0);
    EXPECT_EQ(cv::norm(one.labels, many.labels, cv::NORM_INF), 0);
    EXPECT_EQ(cv::norm(one.instances, many.instances, cv::NORM_INF), 0);
    EXPECT_EQ(cv::norm(one.depth, many.depth, cv::NORM_INF), 0);
  }
}

TEST(Renderer, AntiAliasingBlendsEdgesAndKeepsTheGroundTruthOfThePixelCentre) {
  const World& world = TestWorld();
  const PinholeCamera camera = ScaledKittiCamera(400);
  ViewSettings settings;
  settings.time_s = 2.0;
  RenderOptions point;
  point.samples_per_axis = 1;
  const RenderedView one = Renderer(world, point).Render(camera, world.world_from_cam[5], settings);
  const RenderedView aa = Renderer(world).Render(camera, world.world_from_cam[5], settings);
  EXPECT_EQ(cv::norm(one.labels, aa.labels, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(one.instances, aa.instances, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(one.depth, aa.depth, cv::NORM_INF), 0);
  // Where the label changes between horizontal neighbours, anti-aliased pixels take colours
  // between those of the point-sampled ones; inside regions of one label they hardly change.
  int edges = 0, blended = 0;
  std::vector<double> inside;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 1; u + 1 < camera.width; ++u) {
      const uint8_t label = one.labels.at<uint8_t>(v, u);
      const bool edge =
          one.labels.at<uint8_t>(v, u - 1) != label || one.labels.at<uint8_t>(v, u + 1) != label;
      const cv::Vec3b a = one.color.at<cv::Vec3b>(v, u), b = aa.color.at<cv::Vec3b>(v, u);
      const double difference =
          (std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2])) / 3.0;
      if (edge) {
        ++edges;
        blended += difference > 2;
      } else if (one.labels.at<uint8_t>(v, u - 1) == label) {
        inside.push_back(difference);
      }
    }
  }
  ASSERT_GT(edges, 1000);
  // Measured: 54 % of the edge pixels change by more than 2 grey levels, the median change
  // inside regions is 0 and the 90th percentile 0.33.
  EXPECT_GT(blended, 0.3 * edges) << blended << " of " << edges;
  EXPECT_LT(Percentile(inside, 0.5), 0.5);
  EXPECT_LT(Percentile(inside, 0.9), 2.0);
}

TEST(Renderer, MovingVehiclesMoveAndCarryTheirInstance) {
  const World& world = TestWorld();
  ASSERT_FALSE(world.moving_vehicles.empty());
  const MovingVehicle& vehicle = world.moving_vehicles.front();
  const Pose at0 = vehicle.WorldFromVehicle(0), at1 = vehicle.WorldFromVehicle(1);
  EXPECT_NEAR((at1.translation() - at0.translation()).norm(), vehicle.speed_mps, 0.05);
  EXPECT_EQ(world.instances[vehicle.instance - 1].kind, "moving_car");
  // Seen from 8 m behind, the vehicle's body fills the image centre with its instance id.
  const Renderer renderer(world);
  Pose behind = Pose::Identity();
  behind.translation() = Vec3(0, -1.5, -8);
  const RenderedView view = renderer.Render(ScaledKittiCamera(310), at0 * behind, ViewSettings{});
  EXPECT_EQ(view.instances.at<uint16_t>(view.instances.rows / 2 + 10, view.instances.cols / 2),
            vehicle.instance);
}

}  // namespace
}  // namespace semap::synth
