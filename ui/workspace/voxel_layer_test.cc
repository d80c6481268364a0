#include "ui/workspace/voxel_layer.h"

#include <gtest/gtest.h>

#include <cmath>

#include "octree/semantic_octree.h"
#include "testing.h"

namespace semap::ui {
namespace {

// A 2 m x 2 m wall of points 5 m ahead of the origin at 0.1 m spacing: the left half road (0),
// the right half building (1), leaves of 0.1 m.
SemanticOctree Wall() {
  OctreeOptions options;
  options.resolution_m = 0.1;
  SemanticOctree octree(options, 13, "road13");
  std::vector<Eigen::Vector3f> points;
  std::vector<uint8_t> labels;
  for (int i = 0; i < 20; ++i) {
    for (int j = 0; j < 20; ++j) {
      points.emplace_back(-1.0f + 0.1f * i + 0.05f, -1.0f + 0.1f * j + 0.05f, 5.05f);
      labels.push_back(i < 10 ? 0 : 1);
    }
  }
  octree.InsertLabelled(Eigen::Vector3d::Zero(), points, labels);
  return octree;
}

TEST(VoxelLayerTest, LeavesAreTheOccupiedCellsWithTheirClass) {
  const SemanticOctree octree = Wall();
  const VoxelSet voxels = CollectVoxels(octree, {});
  EXPECT_EQ(voxels.level, 16);
  ASSERT_EQ(voxels.centres.size(), 400u);  // one leaf per point
  int road = 0;
  for (size_t i = 0; i < voxels.centres.size(); ++i) {
    EXPECT_FLOAT_EQ(voxels.sizes[i], 0.1f);
    EXPECT_EQ(voxels.free[i], 0);
    EXPECT_EQ(voxels.labels[i], voxels.centres[i].x() < 0 ? 0 : 1);
    EXPECT_FLOAT_EQ(voxels.confidence[i], 1.0f);
    road += voxels.labels[i] == 0;
  }
  EXPECT_EQ(road, 200);
  // A ray from the origin enters the cube at (-0.95, -0.95) through its front face, z = 5.
  double t = 0;
  const int hit = FirstVoxelOnRay(voxels, Eigen::Vector3d::Zero(), {-0.95, -0.95, 5.0}, false, &t);
  ASSERT_GE(hit, 0);
  EXPECT_EQ(voxels.labels[hit], 0);
  EXPECT_NEAR(t, 1.0, 1e-6);
  EXPECT_EQ(FirstVoxelOnRay(voxels, Eigen::Vector3d::Zero(), {0, 0, -1}, false), -1);  // behind
  EXPECT_EQ(FirstVoxelOnRay(voxels, Eigen::Vector3d::Zero(), {2, 0, 5}, false), -1);   // beside
}

TEST(VoxelLayerTest, LevelCutOffAndLevelOfDetailMergeIntoCoarserCells) {
  const SemanticOctree octree = Wall();
  VoxelLayerOptions options;
  options.max_level = 14;  // cells of 4 leaves = 0.4 m: the 2 m wall spans 5 or 6 per axis
  const VoxelSet coarse = CollectVoxels(octree, options);
  EXPECT_EQ(coarse.level, 14);
  EXPECT_GE(coarse.centres.size(), 25u);
  EXPECT_LE(coarse.centres.size(), 36u);
  for (float size : coarse.sizes) EXPECT_FLOAT_EQ(size, 0.4f);
  options.max_level = 16;
  options.max_voxels = 50;  // level of detail picks the finest level with at most 50 cells
  const VoxelSet lod = CollectVoxels(octree, options);
  EXPECT_LE(lod.centres.size(), 50u);
  EXPECT_EQ(lod.level, 14);  // level 15 (0.2 m) needs 100 or more cells
  EXPECT_NE(semap::testing::ErrorOf([&] {
              options.max_level = 17;
              CollectVoxels(octree, options);
            }).find("1..16"),
            std::string::npos);
}

TEST(VoxelLayerTest, FreeSpaceAppearsOnlyOnRequest) {
  const SemanticOctree octree = Wall();
  VoxelLayerOptions options;
  options.show_free = true;
  const VoxelSet voxels = CollectVoxels(octree, options);
  size_t free = 0;
  for (size_t i = 0; i < voxels.free.size(); ++i) {
    if (voxels.free[i] != 0) {
      ++free;
      EXPECT_EQ(voxels.labels[i], 255);
      EXPECT_LT(voxels.centres[i].z(), 5.0f);  // between the origin and the wall
    }
  }
  EXPECT_GT(free, 0u);
  EXPECT_EQ(voxels.centres.size() - free, 400u);
}

// The proxy drawn while the camera moves (issue 23: the octree at level 16 lagged 5-8 s per
// action): at most the asked number of cubes, every occupied leaf inside one of them, the
// class with the most volume, no free space.
TEST(VoxelLayerTest, CoarsenedCubesCoverEveryLeafWithTheMajorityClass) {
  const SemanticOctree octree = Wall();
  VoxelLayerOptions options;
  options.show_free = true;
  const VoxelSet leaves = CollectVoxels(octree, options);
  ASSERT_GT(leaves.centres.size(), 400u);  // free leaves as well
  const VoxelSet same = CoarsenVoxels(leaves, 1000);
  EXPECT_EQ(same.centres.size(), 400u);  // small enough: the occupied leaves unchanged
  const VoxelSet proxy = CoarsenVoxels(leaves, 120);
  ASSERT_LE(proxy.centres.size(), 120u);
  ASSERT_GT(proxy.centres.size(), 10u);
  for (size_t i = 0; i < proxy.centres.size(); ++i) {
    EXPECT_EQ(proxy.free[i], 0);
    EXPECT_NEAR(proxy.sizes[i], 0.2 * std::round(proxy.sizes[i] / 0.2f), 1e-5);  // 2^k leaves
  }
  int covered = 0;
  for (size_t i = 0; i < leaves.centres.size(); ++i) {
    if (leaves.free[i] != 0) continue;
    for (size_t j = 0; j < proxy.centres.size(); ++j) {
      if ((leaves.centres[i] - proxy.centres[j]).cwiseAbs().maxCoeff() <= 0.5f * proxy.sizes[j]) {
        ++covered;
        // The wall's left half is road, the right half building; a cube straddling x = 0 may
        // take either.
        if (std::abs(proxy.centres[j].x()) > 0.5f * proxy.sizes[j]) {
          EXPECT_EQ(proxy.labels[j], proxy.centres[j].x() < 0 ? 0 : 1);
        }
        break;
      }
    }
  }
  EXPECT_EQ(covered, 400);
}

}  // namespace
}  // namespace semap::ui
