// Real data: the six KITTI HDL-64 scans of ../shared/data/kitti-mini inserted at their LiDAR-ICP
// poses (world = cam0 of frame 0: x right, y down, z forward; the road is ~1.65 m below cam0).

#include <gtest/gtest.h>

#include <cstdio>

#include "io/kitti.h"
#include "octree/octree_sequence.h"
#include "testing.h"

namespace semap {
namespace {

TEST(OctreeKitti, SixScansMapTheRoadAsOccupiedAndTheSpaceAboveAsFree) {
  SEMAP_REQUIRE_SHARED_DATA("kitti-mini/velodyne/000005.bin");
  const auto dir = testing::SharedDataDir() / "kitti-mini";
  const KittiCalib calib = ReadKittiCalib(dir / "calib.txt");
  ASSERT_TRUE(calib.velo_to_cam);
  const Pose cam_from_velo = PoseFromMatrix34(*calib.velo_to_cam);
  const std::vector<Pose> poses = ReadKittiPoses(dir / "poses_estimated_by_lidar_icp.txt");
  ASSERT_EQ(poses.size(), 6U);
  // 20 cm leaves keep the test quick (the benchmark covers 8 cm).
  OctreeOptions options;
  options.resolution_m = 0.2;
  SemanticOctree octree(options, 10, "kitti10");
  for (int i = 0; i < 6; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "velodyne/%06d.bin", i);
    const auto scan = ReadVelodyneScan(dir / name);
    const InsertStats stats = InsertVelodyneScan(octree, scan, poses[i] * cam_from_velo);
    EXPECT_GT(stats.points, 100000);
  }
  octree.UpdateInner();
  std::printf("%s\n", octree.Stats().dump().c_str());

  // The road under the front half of the car at the last frame (cam0 0.5 to 1.5 m ahead; it
  // was seen 4 m ahead by the first scans, closer is the HDL-64's blind ring): the 20 cm layer
  // of road is occupied over most of the 1.6 m x 1 m patch (measured 0.32 m3 of 0.32).
  const Eigen::Vector3d car = poses[5].translation();
  const BoxQuery under =
      octree.QueryBox(car + Eigen::Vector3d(-0.8, 1.2, 0.5), car + Eigen::Vector3d(0.8, 2.0, 1.5));
  std::printf("under the car: occupied %.3f free %.3f unknown %.3f of %.3f m3\n", under.occupied_m3,
              under.free_m3, under.unknown_m3, under.volume_m3);
  const double road_layer = 1.6 * 1.0 * options.resolution_m;
  EXPECT_GT(under.occupied_m3, 0.7 * road_layer);
  EXPECT_LT(under.occupied_m3, 2.0 * road_layer);  // a thin surface, not a block

  // The road 8 to 12 m ahead of the first frame: occupied at road level (measured: the whole
  // 2 m x 4 m layer, 1.6 m3), free 0.5 to 1.2 m above it (the lane ahead is empty).
  const BoxQuery road = octree.QueryBox({-1, 1.4, 8}, {1, 1.9, 12});
  const BoxQuery above = octree.QueryBox({-1, 0.4, 8}, {1, 1.1, 12});
  std::printf(
      "road: occupied %.3f free %.3f unknown %.3f; above: occupied %.3f free %.3f of %.3f\n",
      road.occupied_m3, road.free_m3, road.unknown_m3, above.occupied_m3, above.free_m3,
      above.volume_m3);
  EXPECT_GT(road.occupied_m3, 0.7 * 2 * 4 * options.resolution_m);
  EXPECT_GT(above.free_m3, 0.95 * above.volume_m3);
  EXPECT_EQ(octree.Query({0, 0.8, 10}).state, SpaceState::kFree);
}

}  // namespace
}  // namespace semap
