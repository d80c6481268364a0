#include "octree/octree_crf.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace semap {
namespace {

constexpr int kClasses = 5;

/// Two walls seen from the origin, at x = +5 (class 1) and x = -5 (class 2), with labels on the
/// points of one leaf in 16 only (every 4th leaf row and column): a sparsely labelled scene.
SemanticOctree SparselyLabelledWalls() {
  SemanticOctree octree(OctreeOptions{}, kClasses, "test5");
  for (const auto& [x, label] : {std::pair{5.0F, 1}, std::pair{-5.0F, 2}}) {
    std::vector<Eigen::Vector3f> points;
    std::vector<std::uint8_t> labels;
    for (float y = -1.28F; y < 1.28F; y += 0.02F) {
      for (float z = -1.28F; z < 1.28F; z += 0.02F) {
        points.emplace_back(x, y, z);
        const int iy = static_cast<int>(std::floor(y / 0.08F));
        const int iz = static_cast<int>(std::floor(z / 0.08F));
        labels.push_back(iy % 4 == 0 && iz % 4 == 0 ? label : 255);
      }
    }
    octree.InsertLabelled(Eigen::Vector3d::Zero(), points, labels);
  }
  return octree;
}

TEST(OctreeCrf, HierarchyLowersTheEnergyAndDensifiesTheLabelling) {
  SemanticOctree octree = SparselyLabelledWalls();
  const OctreeCrfSummary summary = RunOctreeCrf(octree, OctreeCrfOptions{});
  std::printf("%lld variables, %lld cliques: labelled %.1f %% -> %.1f %%, energy %.1f -> %.1f\n",
              static_cast<long long>(summary.variables), static_cast<long long>(summary.cliques),
              summary.labelled_before_pct, summary.labelled_after_pct,
              summary.expansion.initial_energy, summary.expansion.final_energy);
  EXPECT_EQ(summary.variables, 2 * 32 * 32);  // two walls of 32 x 32 leaves
  EXPECT_LT(summary.expansion.final_energy, summary.expansion.initial_energy);
  // One leaf in 16 carries labels; the 64 cm cliques (8 x 8 wall leaves, 4 labelled) spread
  // them over every leaf.
  EXPECT_NEAR(summary.labelled_before_pct, 100.0 / 16, 0.5);
  EXPECT_GT(summary.labelled_after_pct, 99.0);
  EXPECT_EQ(summary.freed, 0);
  EXPECT_TRUE(octree.has_crf_labels());
  int wrong = 0, total = 0;
  octree.ForEachLeaf([&](const OctreeLeaf& leaf) {
    if (!leaf.occupied) return true;
    ++total;
    wrong += leaf.label != (leaf.centre.x() > 0 ? 1 : 2);
    return true;
  });
  EXPECT_EQ(total, 2 * 32 * 32);
  EXPECT_EQ(wrong, 0);
  // An unlabelled leaf between labelled ones now answers with its wall's class.
  EXPECT_EQ(octree.Query({5.0, 0.1, 0.1}).label, 1);
  EXPECT_EQ(octree.Query({-5.0, 0.1, 0.1}).label, 2);
}

TEST(OctreeCrf, WithoutCliquesUnlabelledLeavesStayUnlabelled) {
  SemanticOctree octree = SparselyLabelledWalls();
  OctreeCrfOptions options;
  options.clique_depths = {15};
  options.gamma_per_leaf = 1e-3;  // cliques too weak to outweigh the unaries
  const OctreeCrfSummary summary = RunOctreeCrf(octree, options);
  EXPECT_NEAR(summary.labelled_after_pct, summary.labelled_before_pct, 1e-9);
  EXPECT_EQ(octree.Query({5.0, 0.1, 0.1}).label, -1);
  EXPECT_EQ(octree.Query({5.0, 0.01, 0.01}).label, 1);  // a labelled leaf
}

TEST(OctreeCrf, OptionsAreChecked) {
  SemanticOctree octree = SparselyLabelledWalls();
  OctreeCrfOptions options;
  options.clique_depths = {16};
  EXPECT_THROW(RunOctreeCrf(octree, options), Error);
  options = {};
  options.unlabelled_margin = 2;  // above log 5
  EXPECT_THROW(RunOctreeCrf(octree, options), Error);
  options = {};
  options.truncation_ratio = 0.7;
  EXPECT_THROW(RunOctreeCrf(octree, options), Error);
}

}  // namespace
}  // namespace semap
