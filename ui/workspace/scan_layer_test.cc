#include "ui/workspace/scan_layer.h"

#include <gtest/gtest.h>

#include "io/kitti.h"
#include "octree/semantic_octree.h"
#include "testing.h"
#include "ui/workspace/mesh_coloring.h"
#include "ui/workspace/scene_model.h"

namespace semap::ui {
namespace {

// KITTI's velodyne frame: x forward, y left, z up. Its camera frame: x right, y down, z forward.
Pose CamFromVelo() {
  Pose pose = Pose::Identity();
  pose.linear() << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  return pose;
}

// A ground ring 1.7 m below the sensor and a 1.5 m post 10 m ahead: placed in the world of a
// camera 1.65 m above the road at z = 5, and coloured by height.
TEST(ScanLayerTest, PlacesTheScanAndColoursItByHeight) {
  std::vector<Eigen::Vector4f> scan;
  for (int i = 0; i < 360; ++i) {
    const float a = i * static_cast<float>(M_PI) / 180;
    scan.emplace_back(8 * std::cos(a), 8 * std::sin(a), -1.7f, 0.3f);
  }
  for (int i = 0; i <= 15; ++i) scan.emplace_back(10, 0, -1.7f + 0.1f * i, 0.5f);
  scan.emplace_back(std::nanf(""), 0, 0, 0);  // dropped, not drawn at the origin
  Pose world_from_cam = Pose::Identity();
  world_from_cam.translation() = Vec3(0, -1.65, 5);
  const ScanPoints placed = PlaceScan(scan, world_from_cam * CamFromVelo(), nullptr, {});
  ASSERT_EQ(placed.points.size(), 360u + 16);
  ASSERT_EQ(placed.colors.size(), placed.points.size());
  EXPECT_EQ(placed.by_class, 0);
  // The ring's first point is 8 m ahead of the camera, on the road (y = 0.05 below it).
  EXPECT_TRUE(placed.points[0].isApprox(Eigen::Vector3f(0, 0.05f, 13), 1e-5f));
  // The post's top: 10 m ahead of the camera and 1.5 m above the ring.
  EXPECT_TRUE(placed.points.back().isApprox(Eigen::Vector3f(0, -1.45f, 15), 1e-5f));
  // The ring is the scan's ground: the bottom of the ramp; the post's top is 1.5 m up it.
  EXPECT_EQ(placed.colors[0], TurboColor(0));
  EXPECT_EQ(placed.colors.back(), TurboColor(1.5 / kScanHeightRangeM));
}

TEST(ScanLayerTest, PointsInALabelledLeafTakeItsClass) {
  SemanticOctree octree(OctreeOptions{}, 13, "road13");
  // A car (class 2) 10 m ahead, seen from the origin.
  const std::vector<Eigen::Vector3f> car = {{0, -1, 10}};
  const std::vector<std::uint8_t> label = {2};
  for (int i = 0; i < 3; ++i) octree.InsertLabelled(Eigen::Vector3d::Zero(), car, label);
  const std::vector<Eigen::Vector4f> scan = {{0, -1, 10, 0}, {0, -1, 30, 0}};
  std::vector<Rgb> palette(256, Rgb{1, 2, 3});
  palette[2] = {200, 10, 10};
  const ScanPoints placed = PlaceScan(scan, Pose::Identity(), &octree, palette);
  ASSERT_EQ(placed.points.size(), 2u);
  EXPECT_EQ(placed.by_class, 1);
  EXPECT_EQ(placed.colors[0], (Rgb{200, 10, 10}));
  EXPECT_NE(placed.colors[1], (Rgb{200, 10, 10}));  // unknown space: by height
}

// Real data: the six HDL-64 scans of ../shared/data/kitti-mini, placed by their LiDAR-ICP poses.
TEST(ScanLayerTest, RealKittiScanSurroundsItsCamera) {
  SEMAP_REQUIRE_SHARED_DATA("kitti-mini/velodyne/000002.bin");
  const SceneModel model = SceneModel::Open(testing::SharedDataDir() / "kitti-mini");
  const auto scan = FrameScan(model, 2, nullptr);
  ASSERT_TRUE(scan);
  const auto raw = ReadVelodyneScan(testing::SharedDataDir() / "kitti-mini/velodyne/000002.bin");
  EXPECT_EQ(scan->points.size(), raw.size());  // every return is finite
  EXPECT_GT(scan->points.size(), 100000u);     // an HDL-64 sweep holds about 120 000
  const Eigen::Vector3f camera = model.trajectory()[2].translation().cast<float>();
  int near = 0, below = 0;
  for (const Eigen::Vector3f& p : scan->points) {
    near += (p - camera).norm() < 80;   // the HDL-64 reaches about 120 m; most returns are near
    below += p.y() > camera.y() + 1.0;  // the road, 1.65 m under the camera (y down)
  }
  EXPECT_GT(near, 0.95 * scan->points.size());
  EXPECT_GT(below, 0.3 * scan->points.size());
  EXPECT_FALSE(FrameScan(model, 99, nullptr));  // no such frame
}

}  // namespace
}  // namespace semap::ui
