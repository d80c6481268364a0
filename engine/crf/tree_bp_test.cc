#include "crf/tree_bp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace semap::crf {
namespace {

// A random forest of two trees over n nodes, random unaries in [-2, 2], weights in [0, 3].
Energy RandomForest(int n, int labels, std::mt19937& rng) {
  Energy energy(n, labels);
  std::uniform_real_distribution<float> unary(-2.0F, 2.0F);
  std::uniform_real_distribution<float> weight(0.0F, 3.0F);
  for (float& u : energy.unaries()) u = unary(rng);
  for (int i = 1; i < n; ++i) {
    if (i == n / 2) continue;  // node n/2 starts a second tree
    const int parent = i < n / 2 ? std::uniform_int_distribution<int>(0, i - 1)(rng)
                                 : std::uniform_int_distribution<int>(n / 2, i - 1)(rng);
    energy.AddPottsEdge(i, parent, weight(rng));
  }
  return energy;
}

struct Exhaustive {
  std::vector<double> marginals;
  double log_partition = 0.0;
  double minimum = std::numeric_limits<double>::infinity();
};

Exhaustive Enumerate(const Energy& energy) {
  const int n = energy.num_nodes();
  const int l = energy.num_labels();
  Exhaustive out;
  out.marginals.assign(static_cast<std::size_t>(n) * l, 0.0);
  std::vector<Label> x(n, 0);
  double z = 0.0;
  while (true) {
    const double e = energy.Evaluate(x);
    out.minimum = std::min(out.minimum, e);
    const double p = std::exp(-e);
    z += p;
    for (int i = 0; i < n; ++i) out.marginals[i * l + x[i]] += p;
    int k = 0;
    while (k < n && ++x[k] == l) x[k++] = 0;
    if (k == n) break;
  }
  for (double& m : out.marginals) m /= z;
  out.log_partition = std::log(z);
  return out;
}

TEST(TreeBpTest, MarginalsPartitionAndMapMatchEnumeration) {
  std::mt19937 rng(21);
  for (int trial = 0; trial < 100; ++trial) {
    const Energy energy = RandomForest(8, 3, rng);
    const Exhaustive truth = Enumerate(energy);
    const TreeBpResult sum = TreeMarginals(energy);
    // Float marginals from double messages: 1e-6 is float resolution near 1.
    for (std::size_t k = 0; k < truth.marginals.size(); ++k) {
      ASSERT_NEAR(sum.marginals[k], truth.marginals[k], 1e-6) << "trial " << trial;
    }
    ASSERT_NEAR(sum.log_partition, truth.log_partition, 1e-9);
    const TreeBpResult map = TreeMap(energy);
    ASSERT_NEAR(energy.Evaluate(map.labels), truth.minimum, 1e-9) << "trial " << trial;
  }
}

TEST(TreeBpTest, EvidenceThroughUnariesPropagatesAlongTheTree) {
  // A chain 0-1-2-3 with flat unaries except node 0, which is nearly certain of label 2.
  Energy energy(4, 3);
  for (int i = 0; i < 3; ++i) energy.AddPottsEdge(i, i + 1, 2.0F);
  energy.unary(0)[0] = 10.0F;
  energy.unary(0)[1] = 10.0F;
  const TreeBpResult sum = TreeMarginals(energy);
  // Node 1 leans to label 2, and the evidence fades with distance along the chain.
  EXPECT_GT(sum.marginals[1 * 3 + 2], 0.5F);
  for (int i = 2; i < 4; ++i) {
    EXPECT_GT(sum.marginals[i * 3 + 2], 1.0F / 3.0F);
    EXPECT_LT(sum.marginals[i * 3 + 2], sum.marginals[(i - 1) * 3 + 2]);
  }
  EXPECT_EQ(TreeMap(energy).labels, (std::vector<Label>{2, 2, 2, 2}));
}

TEST(TreeBpTest, RejectsCyclesAndCliques) {
  Energy cycle(3, 2);
  cycle.AddPottsEdge(0, 1, 1.0F);
  cycle.AddPottsEdge(1, 2, 1.0F);
  cycle.AddPottsEdge(2, 0, 1.0F);
  EXPECT_THROW(TreeMarginals(cycle), std::invalid_argument);
  Energy repeated(2, 2);
  repeated.AddPottsEdge(0, 1, 1.0F);
  repeated.AddPottsEdge(1, 0, 1.0F);
  EXPECT_THROW(TreeMap(repeated), std::invalid_argument);
  Energy clique(3, 2);
  const std::vector<int> nodes = {0, 1, 2};
  clique.AddRobustPn(nodes, 1.0F, 1.0F);
  EXPECT_THROW(TreeMap(clique), std::invalid_argument);
}

}  // namespace
}  // namespace semap::crf
