// TSDF fusion on analytic depth maps: the zero level set of a plane, watertight and welded
// spheres by marching tetrahedra and cubes across block and tile borders, lossless tile
// roll-out/in, and bad input (NaN/inf/zero depth, pose jumps, unwritable folders, bad tiles).

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "core/error.h"
#include "core/progress.h"
#include "fusion/rolling_tsdf.h"
#include "io/ply.h"
#include "testing.h"

namespace semap {
namespace {

PinholeCamera SmallCamera() {
  return {.fx = 120, .fy = 120, .cx = 79.5, .cy = 59.5, .width = 160, .height = 120};
}

// A camera at `eye` looking at `target` (x right, y down, z forward).
Pose LookAt(const Vec3& eye, const Vec3& target) {
  const Vec3 z = (target - eye).normalized();
  const Vec3 a = std::abs(z.y()) < 0.9 ? Vec3(0, 1, 0) : Vec3(1, 0, 0);
  const Vec3 x = a.cross(z).normalized();
  Pose pose = Pose::Identity();
  pose.linear() << x, z.cross(x), z;
  pose.translation() = eye;
  return pose;
}

// Depth along the optical axis of a sphere; 0 where the ray misses it.
cv::Mat SphereDepth(const PinholeCamera& camera, const Pose& world_from_cam, const Vec3& centre,
                    double radius) {
  cv::Mat depth(camera.height, camera.width, CV_32FC1, cv::Scalar(0));
  const Vec3 c = world_from_cam.translation() - centre;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const Vec3 d = world_from_cam.linear() * camera.Unproject(u, v, 1);
      const double a = d.dot(d), b = 2 * d.dot(c), k = c.dot(c) - radius * radius;
      const double disc = b * b - 4 * a * k;
      if (disc >= 0) depth.at<float>(v, u) = static_cast<float>((-b - std::sqrt(disc)) / (2 * a));
    }
  }
  return depth;
}

// Depth of the plane n . p = offset (camera frame) seen from the origin.
cv::Mat PlaneDepth(const PinholeCamera& camera, const Vec3& n, double offset) {
  cv::Mat depth(camera.height, camera.width, CV_32FC1);
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      depth.at<float>(v, u) = static_cast<float>(offset / n.dot(camera.Unproject(u, v, 1)));
    }
  }
  return depth;
}

const Vec3 kSphereCentre(0.013, 0.027, -0.031);  // on a tile corner, off the voxel grid
constexpr double kRadius = 1.0;

// Views around the sphere: the 6 axis directions and the 8 diagonals.
std::vector<Pose> SphereViews() {
  std::vector<Pose> views;
  for (int x = -1; x <= 1; ++x) {
    for (int y = -1; y <= 1; ++y) {
      for (int z = -1; z <= 1; ++z) {
        const int nonzero = (x != 0) + (y != 0) + (z != 0);
        if (nonzero == 1 || nonzero == 3) {
          const Vec3 eye = kSphereCentre + Vec3(x, y, z).normalized() * 2.5;
          views.push_back(LookAt(eye, kSphereCentre));
        }
      }
    }
  }
  return views;
}

FusionOptions SmallOptions() {
  FusionOptions o;
  o.tsdf.voxel_m = 0.1;
  o.tsdf.max_depth_m = 3.2;
  o.tsdf.pixel_stride = 1;
  o.tsdf.truncation_voxels = 4;  // a 1 m sphere bends within the default band
  o.tile_m = 3.2;                // 4 blocks
  o.max_jump_m = 100;
  return o;
}

// Fuses the sphere views; with `excursion`, drives away in the middle (every tile rolls out)
// and back (they are read back in).
FusionTotals FuseSphere(const FusionOptions& options, const std::filesystem::path& dir,
                        bool excursion = false) {
  RollingTsdf fusion(options, dir);
  const PinholeCamera camera = SmallCamera();
  const std::vector<Pose> views = SphereViews();
  const cv::Mat nothing(camera.height, camera.width, CV_32FC1, cv::Scalar(0));
  for (size_t i = 0; i < views.size(); ++i) {
    if (excursion && i == views.size() / 2) {
      const FrameOutcome away =
          fusion.Integrate(nothing, {}, camera, LookAt(Vec3(40, 0, 40), Vec3(50, 0, 40)));
      EXPECT_FALSE(away.fused);
      EXPECT_EQ(fusion.active().num_blocks(), 0u);
    }
    const FrameOutcome r = fusion.Integrate(SphereDepth(camera, views[i], kSphereCentre, kRadius),
                                            {}, camera, views[i]);
    EXPECT_TRUE(r.fused) << r.problem;
  }
  return fusion.Finish(NullProgress());
}

// Every edge is shared by exactly two faces traversing it in opposite directions.
void ExpectWatertight(const TriangleMesh& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (const Eigen::Vector3i& f : mesh.faces) {
    for (int i = 0; i < 3; ++i) ++directed[{f[i], f[(i + 1) % 3]}];
  }
  int bad = 0;
  for (const auto& [edge, count] : directed) {
    const auto reverse = directed.find({edge.second, edge.first});
    bad += count != 1 || reverse == directed.end() || reverse->second != 1;
  }
  EXPECT_EQ(bad, 0) << "of " << directed.size() << " directed edges";
  std::set<std::array<float, 3>> positions;
  for (const auto& v : mesh.vertices) positions.insert({v.x(), v.y(), v.z()});
  EXPECT_EQ(positions.size(), mesh.num_vertices()) << "vertices not welded";
}

double SignedVolume(const TriangleMesh& mesh) {
  double volume = 0;
  for (const Eigen::Vector3i& f : mesh.faces) {
    volume += mesh.vertices[f[0]].cast<double>().dot(
                  mesh.vertices[f[1]].cast<double>().cross(mesh.vertices[f[2]].cast<double>())) /
              6;
  }
  return volume;
}

class SphereTest : public ::testing::TestWithParam<MeshMethod> {};

TEST_P(SphereTest, WatertightWeldedAndOutwardAcrossTiles) {
  testing::ScratchDir dir;
  FusionOptions options = SmallOptions();
  options.mesh = GetParam();
  const FusionTotals totals = FuseSphere(options, dir.path());
  EXPECT_EQ(totals.tiles, 4);  // the sphere sits on a tile corner
  const TriangleMesh mesh = ReadPlyMesh(dir / "mesh.ply");
  ASSERT_GT(mesh.num_faces(), 1000u);
  ExpectWatertight(mesh);
  // Measured, the same on every run (tetrahedra / cubes): volume 1.0251 / 1.0241 of the
  // sphere's (positive: the faces point outward), largest vertex error 0.532 / 0.376 voxels,
  // mean 0.116 / 0.109 voxels. The bounds sit just outside, for float differences.
  const bool tetrahedra = GetParam() == MeshMethod::kTetrahedra;
  const double exact = 4.0 / 3 * M_PI * std::pow(kRadius, 3);
  EXPECT_NEAR(SignedVolume(mesh) / exact, tetrahedra ? 1.0251 : 1.0241, 0.002);
  double worst = 0, sum = 0;
  for (const auto& v : mesh.vertices) {
    const double e = std::abs((v.cast<double>() - kSphereCentre).norm() - kRadius);
    worst = std::max(worst, e);
    sum += e;
  }
  EXPECT_NEAR(worst / options.tsdf.voxel_m, tetrahedra ? 0.532 : 0.376, 0.01);
  EXPECT_NEAR(sum / mesh.num_vertices() / options.tsdf.voxel_m, tetrahedra ? 0.116 : 0.109, 0.003);
  EXPECT_EQ(mesh.vertex_colors.size(), mesh.num_vertices());
}

INSTANTIATE_TEST_SUITE_P(Methods, SphereTest,
                         ::testing::Values(MeshMethod::kTetrahedra, MeshMethod::kCubes));

TEST(Fusion, PlaneZeroLevelSetWithinAFractionOfAVoxel) {
  testing::ScratchDir dir;
  FusionOptions options = SmallOptions();
  options.tsdf.max_depth_m = 10;
  options.tile_m = 12.8;
  const PinholeCamera camera = SmallCamera();
  const Vec3 n = Vec3(0, std::sin(0.4), std::cos(0.4));
  cv::Mat depth = PlaneDepth(camera, n, 4.0);
  // Bad pixels are ignored: NaN, inf, zero and negative depth.
  depth(cv::Rect(10, 10, 20, 20)).setTo(std::numeric_limits<float>::quiet_NaN());
  depth(cv::Rect(40, 10, 20, 20)).setTo(std::numeric_limits<float>::infinity());
  depth(cv::Rect(70, 10, 20, 20)).setTo(0);
  depth(cv::Rect(100, 10, 20, 20)).setTo(-3);
  RollingTsdf fusion(options, dir.path());
  EXPECT_TRUE(fusion.Integrate(depth, {}, camera, Pose::Identity()).fused);
  fusion.Finish(NullProgress());
  const TriangleMesh mesh = ReadPlyMesh(dir / "mesh.ply");
  ASSERT_GT(mesh.num_vertices(), 500u);
  double worst = 0;
  for (const auto& v : mesh.vertices)
    worst = std::max(worst, std::abs(n.dot(v.cast<double>()) - 4));
  EXPECT_LT(worst, 0.1 * options.tsdf.voxel_m);
}

TEST(Fusion, SigmaWeightingTrustsTheSurerDepth) {
  // One plane seen twice from the same place, at 4.0 m with sigma 1 cm and at 4.3 m with sigma
  // 10 cm, 0.1 m voxels, 0.4 m truncation. The voxels on the optical axis, as truncated
  // distances (tsdf_near, weight; tsdf_far, weight), the near one's weight falling behind its
  // surface from one voxel on:
  //   constant: z = 4.1: (-0.25, 1; 0.5, 1) -> 0.125; z = 4.2: (-0.5, 2/3; 0.25, 1) -> -0.05;
  //             the zero crossing at 4.1 + 0.1 * 0.125 / 0.175 = 4.1714 m.
  //   sigma, weights min(1, (5 cm / sigma)^2) = 1 and 0.25: z = 4.0: (0, 1; 0.75, 0.25) -> 0.15;
  //             z = 4.1: (-0.25, 1; 0.5, 0.25) -> -0.1; the crossing at 4.06 m.
  const PinholeCamera camera = SmallCamera();
  const Vec3 n(0, 0, 1);
  const cv::Mat near = PlaneDepth(camera, n, 4.0), far = PlaneDepth(camera, n, 4.3);
  const cv::Mat sure(near.size(), CV_32FC1, cv::Scalar(0.01F));
  const cv::Mat unsure(near.size(), CV_32FC1, cv::Scalar(0.1F));
  auto fused_depth = [&](TsdfOptions::Weighting weighting, bool with_sigma = true) {
    testing::ScratchDir dir;
    FusionOptions options = SmallOptions();
    options.tsdf.max_depth_m = 10;
    options.tile_m = 12.8;
    options.tsdf.weighting = weighting;
    RollingTsdf fusion(options, dir.path());
    EXPECT_TRUE(
        fusion.Integrate(near, {}, camera, Pose::Identity(), with_sigma ? sure : cv::Mat()).fused);
    EXPECT_TRUE(
        fusion.Integrate(far, {}, camera, Pose::Identity(), with_sigma ? unsure : cv::Mat()).fused);
    fusion.Finish(NullProgress());
    const TriangleMesh mesh = ReadPlyMesh(dir / "mesh.ply");
    EXPECT_GT(mesh.num_vertices(), 500u);
    double sum = 0;
    for (const auto& v : mesh.vertices) sum += v.z();
    return sum / static_cast<double>(mesh.num_vertices());
  };
  // Every vertex lies on the crossing (fronto-parallel plane); float accumulation: 1e-4 m.
  EXPECT_NEAR(fused_depth(TsdfOptions::Weighting::kConstant), 4.1714, 1e-4);
  EXPECT_NEAR(fused_depth(TsdfOptions::Weighting::kSigma), 4.06, 1e-4);
  // Without sigma maps the depth counts as exact, as ground truth does: constant weights.
  EXPECT_NEAR(fused_depth(TsdfOptions::Weighting::kSigma, false), 4.1714, 1e-4);

  // A sigma map of another size is an error.
  testing::ScratchDir dir;
  FusionOptions options = SmallOptions();
  options.tsdf.weighting = TsdfOptions::Weighting::kSigma;
  RollingTsdf fusion(options, dir.path());
  EXPECT_THROW(fusion.Integrate(near, {}, camera, Pose::Identity(), cv::Mat(4, 4, CV_32FC1)),
               Error);
}

TEST(Fusion, TileRollOutAndInIsLossless) {
  testing::ScratchDir a, b;
  FusionOptions options = SmallOptions();
  const FusionTotals straight = FuseSphere(options, a.path());
  const FusionTotals excursion = FuseSphere(options, b.path(), true);
  EXPECT_EQ(straight.tile_reloads, 0);
  EXPECT_EQ(excursion.tile_reloads, 4);
  for (const std::string& file : straight.outputs) {
    EXPECT_EQ(testing::ReadFile(a / file), testing::ReadFile(b / file)) << file;
  }
}

TEST(Fusion, TileFileRoundTripKeepsEveryByteAndLabelScores) {
  testing::ScratchDir dir;
  TsdfOptions options;
  options.label_classes = 3;
  TsdfVolume volume(options);
  for (int i = 0; i < 5; ++i) {
    auto block = volume.NewBlock();
    for (int v = 0; v < kBlockVoxels; ++v) {
      block->voxels[v] = {std::sin(v * 0.1f + i), float(v % 7), {uint8_t(v), uint8_t(i), 9}, 0};
    }
    for (size_t s = 0; s < block->label_scores.size(); ++s) block->label_scores[s] = s * 31 + i;
    volume.Insert(BlockKey(-1 - i % 4, i - 2, i % 4), std::move(block));  // in tile (-1, 0)
  }
  const auto path = dir / "t.tsdf";
  WriteTileFile(path, {-1, 0}, 4, volume);
  TsdfVolume back(options);
  ReadTileFile(path, {-1, 0}, 4, &back);
  ASSERT_EQ(back.num_blocks(), volume.num_blocks());
  for (const BlockKey& key : volume.Keys()) EXPECT_TRUE(*back.Find(key) == *volume.Find(key));

  const std::string bytes = testing::ReadFile(path);
  testing::WriteFile(path, bytes.substr(0, bytes.size() - 100));
  EXPECT_NE(testing::ErrorOf([&] {
              ReadTileFile(path, {-1, 0}, 4, &back);
            }).find("truncated"),
            std::string::npos);
  testing::WriteFile(path, "not a tile");
  EXPECT_NE(testing::ErrorOf([&] {
              ReadTileFile(path, {-1, 0}, 4, &back);
            }).find("t.tsdf"),
            std::string::npos);
  std::string other_version = bytes;
  other_version[8] = 7;
  testing::WriteFile(path, other_version);
  EXPECT_NE(testing::ErrorOf([&] {
              ReadTileFile(path, {-1, 0}, 4, &back);
            }).find("version 7"),
            std::string::npos);
  testing::WriteFile(path, bytes);
  TsdfVolume finer(TsdfOptions{.voxel_m = 0.05, .label_classes = 3});
  EXPECT_NE(testing::ErrorOf([&] {
              ReadTileFile(path, {-1, 0}, 4, &finer);
            }).find("voxel"),
            std::string::npos);
}

TEST(Fusion, BadFramesAreSkippedWithTheReason) {
  testing::ScratchDir dir;
  FusionOptions options = SmallOptions();
  options.max_jump_m = 5;
  options.tsdf.max_depth_m = 10;
  options.tile_m = 12.8;
  const PinholeCamera camera = SmallCamera();
  RollingTsdf fusion(options, dir.path());
  const cv::Mat plane = PlaneDepth(camera, Vec3(0, 0, 1), 4);
  EXPECT_TRUE(fusion.Integrate(plane, {}, camera, Pose::Identity()).fused);
  Pose jump = Pose::Identity();
  jump.translation() = Vec3(100, 0, 0);
  const FrameOutcome jumped = fusion.Integrate(plane, {}, camera, jump);
  EXPECT_FALSE(jumped.fused);
  EXPECT_NE(jumped.problem.find("jumps 100 m"), std::string::npos) << jumped.problem;
  Pose nan = Pose::Identity();
  nan.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(fusion.Integrate(plane, {}, camera, nan).problem.find("not finite"), std::string::npos);
  const cv::Mat all_nan(plane.size(), CV_32FC1, cv::Scalar(std::nanf("")));
  EXPECT_FALSE(fusion.Integrate(all_nan, {}, camera, Pose::Identity()).fused);
  EXPECT_TRUE(fusion.Integrate(plane, {}, camera, Pose::Identity()).fused);  // back on track
  EXPECT_NE(testing::ErrorOf([&] {
              fusion.Integrate(cv::Mat(10, 10, CV_32FC1), {}, camera, Pose::Identity());
            }).find("depth map"),
            std::string::npos);
  const FusionTotals totals = fusion.Finish(NullProgress());
  EXPECT_EQ(totals.tiles, 2);  // the plane straddles x = 0
  EXPECT_GT(totals.faces, 100u);
}

TEST(Fusion, UnwritableFolderAndBadOptionsAreErrors) {
  testing::ScratchDir dir;
  testing::WriteFile(dir / "file", "x");
  EXPECT_NE(
      testing::ErrorOf([&] { RollingTsdf(SmallOptions(), dir / "file" / "fusion"); }).find("file"),
      std::string::npos);
  FusionOptions options = SmallOptions();
  options.tsdf.voxel_m = 0;
  EXPECT_NE(testing::ErrorOf([&] { options.Check(); }).find("voxel"), std::string::npos);
  options = SmallOptions();
  options.tsdf.max_depth_m = 50;
  EXPECT_NE(testing::ErrorOf([&] { options.Check(); }).find("maximum depth"), std::string::npos);
}

}  // namespace
}  // namespace semap
