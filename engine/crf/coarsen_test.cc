#include "crf/coarsen.h"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

namespace semap::crf {
namespace {

// A random energy over 30 nodes, 4 labels, with edges inside and between groups and cliques
// that span one or several groups; optionally class-weighted Potts.
Energy RandomEnergy(std::mt19937& rng, bool class_weighted) {
  Energy e(30, 4);
  std::uniform_real_distribution<float> u(-1.0F, 2.0F), w(0.0F, 1.0F);
  for (float& v : e.unaries()) v = u(rng);
  std::uniform_int_distribution<int> node(0, 29);
  for (int k = 0; k < 80; ++k) {
    const int i = node(rng), j = node(rng);
    if (i != j) e.AddPottsEdge(i, j, w(rng));
  }
  e.AddRobustPn(std::vector<int>{0, 1, 2}, 1.5F, 1.0F);  // inside group 0 below: vanishes
  for (int c = 0; c < 6; ++c) {
    std::vector<int> members;
    std::vector<float> weights;
    for (int i = 0; i < 30; ++i) {
      if (w(rng) < 0.3F) {
        members.push_back(i);
        weights.push_back(0.5F + w(rng));
      }
    }
    if (members.size() >= 2) e.AddRobustPn(members, 1.0F + 2.0F * w(rng), 0.5F + w(rng), weights);
  }
  if (class_weighted) {
    const std::vector<float> costs = {1.0F, 0.0F, 0.4F, 1.7F};
    e.SetBoundaryCosts(costs);
  }
  return e;
}

TEST(CoarsenEnergyTest, EqualsTheFineEnergyOnGroupConstantLabellings) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const Energy fine = RandomEnergy(rng, trial % 2 == 1);
    // Groups: nodes 0-2 together (the clique inside one group), the rest in random groups of 7.
    std::vector<std::uint32_t> group(30);
    std::uniform_int_distribution<std::uint32_t> pick(1, 6);
    for (int i = 0; i < 30; ++i) group[i] = i < 3 ? 0 : pick(rng);
    const Energy coarse = CoarsenEnergy(fine, group, 7);
    ASSERT_EQ(coarse.num_nodes(), 7);
    ASSERT_EQ(coarse.num_labels(), 4);
    // Each pair of groups has at most one coarse edge.
    EXPECT_LE(coarse.edges().size(), 21U);
    std::uniform_int_distribution<Label> label(0, 3);
    for (int k = 0; k < 50; ++k) {
      std::vector<Label> y(7), x(30);
      for (Label& l : y) l = label(rng);
      for (int i = 0; i < 30; ++i) x[i] = y[group[i]];
      // Sums of up to 80 float terms in another order: relative 1e-5.
      EXPECT_NEAR(coarse.Evaluate(y), fine.Evaluate(x), 1e-5 * std::abs(fine.Evaluate(x)) + 1e-5);
    }
  }
}

TEST(CoarsenEnergyTest, GridBlocksNumberTheHalfSizeGrid) {
  // 5 x 3 pixels -> 3 x 2 blocks; the last column and row form half blocks.
  const std::vector<std::uint32_t> expected = {0, 0, 1, 1, 2,  //
                                               0, 0, 1, 1, 2,  //
                                               3, 3, 4, 4, 5};
  EXPECT_EQ(GridBlocks(5, 3), expected);
  EXPECT_TRUE(GridBlocks(0, 4).empty());
}

TEST(CoarsenEnergyTest, RejectsBadGroupMaps) {
  Energy e(3, 2);
  EXPECT_THROW(CoarsenEnergy(e, std::vector<std::uint32_t>{0, 1}, 2), std::invalid_argument);
  EXPECT_THROW(CoarsenEnergy(e, std::vector<std::uint32_t>{0, 1, 2}, 2), std::invalid_argument);
  EXPECT_THROW(GridBlocks(-1, 2), std::invalid_argument);
}

}  // namespace
}  // namespace semap::crf
