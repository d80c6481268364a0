#include "octree/semantic_octree.h"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <array>
#include <cmath>
#include <map>
#include <memory>

#include "core/error.h"
#include "io/ply.h"
#include "testing.h"

namespace semap {
namespace {

constexpr int kClasses = 5;

float OctreeLogOdds(double p) { return static_cast<float>(std::log(p / (1 - p))); }

/// A 2 m x 2 m wall at x = 5 seen from the origin, points every 2 cm (16 per 8 cm leaf face).
std::vector<Eigen::Vector3f> Wall(float x = 5.0F) {
  std::vector<Eigen::Vector3f> points;
  for (float y = -1; y <= 1; y += 0.02F) {
    for (float z = -1; z <= 1; z += 0.02F) points.emplace_back(x, y, z);
  }
  return points;
}

SemanticOctree WallTree(std::uint8_t label = 3, const std::string& label_set = "object4") {
  SemanticOctree octree(OctreeOptions{}, kClasses, label_set);
  const auto wall = Wall();
  const std::vector<std::uint8_t> labels(wall.size(), label);
  octree.InsertLabelled(Eigen::Vector3d::Zero(), wall, labels);
  return octree;
}

TEST(SemanticOctree, RayCastingFreesSpaceAndOccupiesEndpoints) {
  const SemanticOctree octree = WallTree();
  // The 8 cm leaf holding x = 5.0 spans [4.96, 5.04].
  const PointQuery wall = octree.Query({5.0, 0.3, -0.2});
  EXPECT_EQ(wall.state, SpaceState::kOccupied);
  EXPECT_EQ(wall.label, 3);
  EXPECT_GT(wall.occupancy, 0.6);
  EXPECT_DOUBLE_EQ(wall.leaf_size_m, 0.08);
  for (double x : {0.5, 2.5, 4.9}) {
    const PointQuery q = octree.Query({x, 0.05 * x, -0.1 * x});
    EXPECT_EQ(q.state, SpaceState::kFree) << x;
    EXPECT_EQ(q.label, -1);
    EXPECT_LT(q.occupancy, 0.5);
  }
  EXPECT_EQ(octree.Query({5.1, 0, 0}).state, SpaceState::kUnknown);  // behind the wall
  EXPECT_EQ(octree.Query({0, 4, 0}).state, SpaceState::kUnknown);    // never seen
  EXPECT_EQ(octree.Query({1e6, 0, 0}).state, SpaceState::kUnknown);  // outside the tree
}

TEST(SemanticOctree, RaysBeyondMaximumRangeOnlyFreeSpace) {
  OctreeOptions options;
  options.max_range_m = 3;
  SemanticOctree octree(options, kClasses, "test5");
  const auto wall = Wall();
  const std::vector<std::uint8_t> labels(wall.size(), 1);
  const InsertStats stats = octree.InsertLabelled(Eigen::Vector3d::Zero(), wall, labels);
  EXPECT_EQ(stats.labelled_points, 0);
  EXPECT_EQ(octree.Query({2.5, 0, 0}).state, SpaceState::kFree);
  EXPECT_EQ(octree.Query({4.0, 0, 0}).state, SpaceState::kUnknown);
  EXPECT_EQ(octree.Query({5.0, 0, 0}).state, SpaceState::kUnknown);
}

TEST(SemanticOctree, ClassScoresAccumulateAndTheArgmaxWins) {
  SemanticOctree octree(OctreeOptions{}, 3, "test3");
  const std::vector<Eigen::Vector3f> point = {{2.0F, 0.0F, 0.0F}};
  octree.Insert(Eigen::Vector3d::Zero(), point, std::vector<float>{0.6F, 0.4F, 0.0F});
  EXPECT_EQ(octree.Query({2, 0, 0}).label, 0);
  octree.Insert(Eigen::Vector3d::Zero(), point, std::vector<float>{0.0F, 0.2F, 0.8F});
  EXPECT_EQ(octree.Query({2, 0, 0}).label, 2);
  std::vector<std::uint16_t> scores;
  octree.ForEachLeaf([&](const OctreeLeaf& leaf) {
    if (leaf.occupied) scores.assign(leaf.scores.begin(), leaf.scores.end());
    return true;
  });
  // Probabilities x 255, rounded: 153 + 0, 102 + 51, 0 + 204.
  EXPECT_EQ(scores, (std::vector<std::uint16_t>{153, 153, 204}));
  EXPECT_THROW(octree.Insert(Eigen::Vector3d::Zero(), point, std::vector<float>{0.5F}), Error);
}

TEST(SemanticOctree, CountsHalveInsteadOfOverflowing) {
  SemanticOctree octree(OctreeOptions{}, 2, "test2");
  const std::vector<Eigen::Vector3f> point = {{1.0F, 1.0F, 1.0F}};
  for (int i = 0; i < 300; ++i) {
    octree.InsertLabelled(Eigen::Vector3d::Zero(), point, std::vector<std::uint8_t>{1});
  }
  octree.InsertLabelled(Eigen::Vector3d::Zero(), point, std::vector<std::uint8_t>{0});
  octree.ForEachLeaf([&](const OctreeLeaf& leaf) {
    if (!leaf.occupied) return true;
    // 257 x 255 = 65535 fills the count; the 258th point halves it to 32767 before adding its
    // 255, and the remaining 42 add theirs: 32767 + 43 x 255 = 43732.
    EXPECT_EQ(leaf.scores[1], 43732);
    EXPECT_EQ(leaf.scores[0], 255);
    EXPECT_EQ(leaf.label, 1);
    return true;
  });
}

// Every leaf of a tree as (centre, size) -> (log-odds, counts), at the maximum depth or pruned.
std::map<std::array<float, 4>, std::pair<float, std::vector<std::uint16_t>>> Leaves(
    const SemanticOctree& octree) {
  std::map<std::array<float, 4>, std::pair<float, std::vector<std::uint16_t>>> leaves;
  octree.ForEachLeaf([&](const OctreeLeaf& leaf) {
    leaves[{static_cast<float>(leaf.centre.x()), static_cast<float>(leaf.centre.y()),
            static_cast<float>(leaf.centre.z()), static_cast<float>(leaf.size_m)}] = {
        leaf.log_odds, {leaf.scores.begin(), leaf.scores.end()}};
    return true;
  });
  return leaves;
}

TEST(SemanticOctree, TreesOfDisjointFramesAddUpToTheTreeOfAll) {
  // Two views of a wall and a post from different places, crossing each other's free space:
  // inserted one after the other into one tree, or each into its own tree and added.
  const auto wall = Wall();
  std::vector<Eigen::Vector3f> post;
  for (float y = -1; y <= 1; y += 0.02F) post.emplace_back(3.0F, y, 0.5F);
  const Eigen::Vector3d from_a = Eigen::Vector3d::Zero(), from_b(1.0, 0.2, 1.5);
  const std::vector<std::uint8_t> wall_labels(wall.size(), 3), post_labels(post.size(), 1);
  SemanticOctree both(OctreeOptions{}, kClasses, "object4");
  both.InsertLabelled(from_a, wall, wall_labels);
  both.InsertLabelled(from_b, post, post_labels);
  SemanticOctree a(OctreeOptions{}, kClasses, "object4"), b(OctreeOptions{}, kClasses, "object4");
  a.InsertLabelled(from_a, wall, wall_labels);
  b.InsertLabelled(from_b, post, post_labels);
  a.Add(b);
  a.Prune();
  both.Prune();
  const auto expected = Leaves(both), merged = Leaves(a);
  ASSERT_EQ(merged.size(), expected.size());
  int free_twice = 0;  // leaves both views freed: their log-odds are the sum of two misses
  for (const auto& [leaf, value] : expected) {
    const auto it = merged.find(leaf);
    ASSERT_NE(it, merged.end());
    EXPECT_FLOAT_EQ(it->second.first, value.first);
    EXPECT_EQ(it->second.second, value.second);
    free_twice += value.first < 1.5F * OctreeLogOdds(OctreeOptions{}.prob_miss);
  }
  EXPECT_GT(free_twice, 0);
  // Class counts add, and the sum is clamped as OctoMap clamps.
  SemanticOctree c = WallTree(3), d = WallTree(3);
  for (int i = 0; i < 5; ++i) c.Add(d);
  EXPECT_FLOAT_EQ(c.Query({5.0, 0.3, -0.2}).occupancy, OctreeOptions{}.clamp_max);
  EXPECT_EQ(c.Query({5.0, 0.3, -0.2}).label, 3);
  SemanticOctree other(OctreeOptions{}, kClasses, "road13");
  EXPECT_THROW(c.Add(other), Error);
}

TEST(SemanticOctree, BoxQueriesSplitTheVolume) {
  const SemanticOctree octree = WallTree();
  // Leaf centres are floats in OctoMap, so volumes agree to ~1e-8 m3.
  // Inside the cone of rays (the wall's rays are 1.2 cm apart at x = 3, so every leaf is hit).
  const BoxQuery free = octree.QueryBox({3, -0.3, -0.3}, {4, 0.3, 0.3});
  EXPECT_NEAR(free.free_m3, free.volume_m3, 1e-7);
  EXPECT_EQ(free.occupied_m3, 0);
  // Exactly the wall's leaf layer.
  const BoxQuery wall = octree.QueryBox({4.96, -0.4, -0.4}, {5.04, 0.4, 0.4});
  EXPECT_NEAR(wall.occupied_m3, wall.volume_m3, 1e-7);
  EXPECT_NEAR(wall.occupied_by_class_m3[3], wall.volume_m3, 1e-7);
  // Half in the wall layer, half behind it.
  const BoxQuery half = octree.QueryBox({5.0, -0.4, -0.4}, {5.08, 0.4, 0.4});
  EXPECT_NEAR(half.occupied_m3, half.volume_m3 / 2, 1e-7);
  EXPECT_NEAR(half.unknown_m3, half.volume_m3 / 2, 1e-7);
  EXPECT_THROW(octree.QueryBox({1, 1, 1}, {0, 2, 2}), Error);
}

TEST(SemanticOctree, SemanticFileRoundTripsAndRejectsBadFiles) {
  testing::ScratchDir dir;
  SemanticOctree octree = WallTree(2);
  octree.Prune();  // pruned free space must survive the round trip too
  octree.Write(dir / "tree.sot");
  const SemanticOctree back = SemanticOctree::Read(dir / "tree.sot");
  EXPECT_EQ(back.label_set(), "object4");
  EXPECT_EQ(back.num_classes(), kClasses);
  EXPECT_EQ(back.num_nodes(), octree.num_nodes());
  EXPECT_EQ(back.Stats(), octree.Stats());
  EXPECT_EQ(back.Query({5, 0, 0}).label, 2);
  back.Write(dir / "again.sot");
  const std::string bytes = testing::ReadFile(dir / "tree.sot");
  EXPECT_EQ(testing::ReadFile(dir / "again.sot"), bytes);

  auto error_of = [&](const std::string& content) {
    testing::WriteFile(dir / "bad.sot", content);
    return testing::ErrorOf([&] { SemanticOctree::Read(dir / "bad.sot"); });
  };
  EXPECT_NE(error_of(bytes.substr(0, bytes.size() - 3)).find("truncated"), std::string::npos);
  EXPECT_NE(error_of(bytes.substr(0, 20)).find("truncated"), std::string::npos);
  EXPECT_NE(error_of("not an octree at all").find("not a Semap"), std::string::npos);
  std::string other_version = bytes;
  other_version[8] = 9;
  EXPECT_NE(error_of(other_version).find("version 9"), std::string::npos);
  EXPECT_NE(error_of(bytes + "x").find("unexpected bytes"), std::string::npos);
  EXPECT_NE(testing::ErrorOf([&] { SemanticOctree::Read(dir / "missing.sot"); }), "no error");
  // A label set Semap does not have is the file's problem, not resources/labels/nope.json's.
  WallTree(2, "nope").Write(dir / "nope.sot");
  const std::string unknown = testing::ErrorOf([&] { SemanticOctree::Read(dir / "nope.sot"); });
  EXPECT_NE(unknown.find("nope.sot: names the label set 'nope'"), std::string::npos) << unknown;
}

TEST(SemanticOctree, OtFileIsReadByOctoMap) {
  testing::ScratchDir dir;
  const SemanticOctree octree = WallTree();
  octree.WriteOt(dir / "tree.ot");
  std::unique_ptr<octomap::AbstractOcTree> read(
      octomap::AbstractOcTree::read((dir / "tree.ot").string()));
  ASSERT_NE(read, nullptr);
  auto* plain = dynamic_cast<octomap::OcTree*>(read.get());
  ASSERT_NE(plain, nullptr);
  EXPECT_DOUBLE_EQ(plain->getResolution(), 0.08);
  EXPECT_EQ(plain->size(), octree.num_nodes());
  const octomap::OcTreeNode* wall = plain->search(5.0, 0.3, -0.2);
  ASSERT_NE(wall, nullptr);
  EXPECT_TRUE(plain->isNodeOccupied(wall));
  const octomap::OcTreeNode* free = plain->search(2.5, 0.0, 0.0);
  ASSERT_NE(free, nullptr);
  EXPECT_FALSE(plain->isNodeOccupied(free));
  EXPECT_EQ(plain->search(5.1, 0.0, 0.0), nullptr);
}

TEST(SemanticOctree, LabelledVoxelsPly) {
  testing::ScratchDir dir;
  const SemanticOctree octree = WallTree(4);
  const std::vector<std::array<std::uint8_t, 3>> colors(kClasses, {10, 20, 30});
  octree.WriteLabelledPly(dir / "voxels.ply", colors);
  const PointCloud cloud = ReadPlyPointCloud(dir / "voxels.ply");
  // The 2 m wall covers 26 x 26 leaves (y, z in [-1.04, 1.04]).
  EXPECT_EQ(cloud.points.size(), 26U * 26U);
  EXPECT_EQ(cloud.labels, std::vector<std::uint8_t>(cloud.points.size(), 4));
  for (const auto& p : cloud.points) EXPECT_NEAR(p.x(), 5.0F, 1e-5F);
  EXPECT_THROW(octree.WriteLabelledPly(dir / "x.ply", {}), Error);
}

TEST(SemanticOctree, OptionsAreChecked) {
  OctreeOptions options;
  options.resolution_m = 0;
  EXPECT_THROW(options.Check(), Error);
  options = {};
  options.prob_hit = 0.4;
  EXPECT_THROW(options.Check(), Error);
  EXPECT_THROW(SemanticOctree(OctreeOptions{}, 0, "none"), Error);
}

}  // namespace
}  // namespace semap
