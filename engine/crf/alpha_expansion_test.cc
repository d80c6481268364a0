#include "crf/alpha_expansion.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

namespace semap::crf {
namespace {

struct RandomProblem {
  int nodes = 8;
  int labels = 2;
  int edges = 14;
  int cliques = 2;
  bool nonnegative_unaries = false;
  /// Large unary spreads let pruning fix nodes inside cliques, which exercises that path.
  float unary_scale = 1.0F;
  /// Class-weighted Potts: a boundary cost in [0, 2] per label, one label in four free (0).
  bool class_weighted = false;
};

Energy MakeRandomEnergy(const RandomProblem& p, std::mt19937& rng) {
  Energy energy(p.nodes, p.labels);
  std::uniform_real_distribution<float> unary(p.nonnegative_unaries ? 0.0F : -p.unary_scale,
                                              2.0F * p.unary_scale);
  for (float& u : energy.unaries()) u = unary(rng);
  std::uniform_int_distribution<int> node(0, p.nodes - 1);
  std::uniform_real_distribution<float> weight(0.0F, 1.0F);
  for (int e = 0; e < p.edges; ++e) {
    const int i = node(rng);
    const int j = node(rng);
    if (i != j) energy.AddPottsEdge(i, j, weight(rng));
  }
  for (int c = 0; c < p.cliques; ++c) {
    std::vector<int> members(p.nodes);
    for (int i = 0; i < p.nodes; ++i) members[i] = i;
    std::shuffle(members.begin(), members.end(), rng);
    members.resize(std::uniform_int_distribution<int>(3, p.nodes)(rng));
    std::vector<float> weights(members.size());
    for (float& w : weights) w = 0.5F + weight(rng);
    energy.AddRobustPn(members, 1.0F + 2.0F * weight(rng), 0.2F + 2.0F * weight(rng), weights);
  }
  if (p.class_weighted) {
    std::vector<float> costs(p.labels);
    for (float& c : costs) c = weight(rng) < 0.25F ? 0.0F : 2.0F * weight(rng);
    energy.SetBoundaryCosts(costs);
  }
  return energy;
}

// Exhaustive minimum over all labellings (L^n of them).
double BruteForceMinimum(const Energy& energy) {
  const int n = energy.num_nodes();
  const int l = energy.num_labels();
  std::vector<Label> x(n, 0);
  double best = std::numeric_limits<double>::infinity();
  while (true) {
    best = std::min(best, energy.Evaluate(x));
    int k = 0;
    while (k < n && ++x[k] == l) x[k++] = 0;
    if (k == n) return best;
  }
}

// The best expansion move to `alpha` from `x`, by enumerating every subset of nodes.
double BestExpansionMove(const Energy& energy, const std::vector<Label>& x, Label alpha) {
  std::vector<int> movable;
  for (int i = 0; i < energy.num_nodes(); ++i) {
    if (x[i] != alpha) movable.push_back(i);
  }
  double best = std::numeric_limits<double>::infinity();
  for (std::uint32_t mask = 0; mask < (1U << movable.size()); ++mask) {
    std::vector<Label> y = x;
    for (std::size_t k = 0; k < movable.size(); ++k) {
      if (mask & (1U << k)) y[movable[k]] = alpha;
    }
    best = std::min(best, energy.Evaluate(y));
  }
  return best;
}

TEST(AlphaExpansionTest, TwoLabelsReachTheGlobalMinimumWithHigherOrderTerms) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const float scale = trial % 2 == 0 ? 1.0F : 8.0F;
    const Energy energy = MakeRandomEnergy({.nodes = 10,
                                            .labels = 2,
                                            .cliques = 3,
                                            .unary_scale = scale,
                                            .class_weighted = trial >= 100},
                                           rng);
    std::vector<Label> labels;
    // Odd trials chain two-member copies of each auxiliary node (hub_degree 2).
    const ExpansionSummary summary =
        AlphaExpansion(energy, labels, {.hub_degree = trial % 4 < 2 ? 24 : 2});
    // Float capacities in the cut against double brute force: 1e-4 covers the rounding of
    // energies of order 10.
    ASSERT_NEAR(summary.final_energy, BruteForceMinimum(energy), 1e-4) << "trial " << trial;
    ASSERT_NEAR(summary.final_energy, energy.Evaluate(labels), 1e-9);
  }
}

TEST(AlphaExpansionTest, ResultAdmitsNoImprovingExpansionMove) {
  // Checks the graph construction of every move, Robust P^N and class-weighted Potts included: at
  // convergence no move found by enumeration may beat the labelling the cuts reached.
  std::mt19937 rng(11);
  for (int trial = 0; trial < 400; ++trial) {
    const float scale = trial % 2 == 0 ? 1.0F : 8.0F;
    const Energy energy = MakeRandomEnergy({.nodes = 9,
                                            .labels = 4,
                                            .cliques = 3,
                                            .unary_scale = scale,
                                            .class_weighted = trial >= 200},
                                           rng);
    std::vector<Label> labels(energy.num_nodes());
    for (Label& l : labels) l = std::uniform_int_distribution<Label>(0, 3)(rng);
    const ExpansionSummary summary =
        AlphaExpansion(energy, labels, {.max_sweeps = 50, .hub_degree = trial % 4 < 2 ? 0 : 3});
    for (Label alpha = 0; alpha < 4; ++alpha) {
      ASSERT_GE(BestExpansionMove(energy, labels, alpha), summary.final_energy - 1e-4)
          << "trial " << trial << " alpha " << alpha;
    }
  }
}

TEST(AlphaExpansionTest, PottsResultIsWithinTwiceTheOptimum) {
  // Boykov, Veksler, Zabih 2001: for Potts with non-negative terms, E(x) <= 2 E(x*).
  std::mt19937 rng(3);
  double worst_ratio = 1.0;
  for (int trial = 0; trial < 60; ++trial) {
    const Energy energy = MakeRandomEnergy(
        {.nodes = 7, .labels = 3, .edges = 16, .cliques = 0, .nonnegative_unaries = true}, rng);
    std::vector<Label> labels;
    const ExpansionSummary summary = AlphaExpansion(energy, labels, {.max_sweeps = 20});
    const double optimum = BruteForceMinimum(energy);
    ASSERT_LE(summary.final_energy, 2.0 * optimum + 1e-6);
    worst_ratio = std::max(worst_ratio, summary.final_energy / optimum);
  }
  // In practice expansion is far inside the bound on these problems.
  EXPECT_LT(worst_ratio, 1.5);
}

TEST(AlphaExpansionTest, EnergyNeverIncreasesAndPruningIsExact) {
  // A 60x40 grid with noisy unaries over 5 labels, 4-connected Potts and square cliques.
  const int w = 60;
  const int h = 40;
  std::mt19937 rng(5);
  Energy energy(w * h, 5);
  std::normal_distribution<float> noise(0.0F, 1.0F);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int truth = (x / 15 + y / 20) % 5;
      auto u = energy.unary(y * w + x);
      for (int l = 0; l < 5; ++l) u[l] = (l == truth ? 0.0F : 1.0F) + noise(rng);
      if (x + 1 < w) energy.AddPottsEdge(y * w + x, y * w + x + 1, 0.6F);
      if (y + 1 < h) energy.AddPottsEdge(y * w + x, (y + 1) * w + x, 0.6F);
    }
  }
  for (int y0 = 0; y0 < h; y0 += 10) {
    for (int x0 = 0; x0 < w; x0 += 10) {
      std::vector<int> block;
      for (int y = y0; y < y0 + 10; ++y) {
        for (int x = x0; x < x0 + 10; ++x) block.push_back(y * w + x);
      }
      energy.AddRobustPn(block, 20.0F, 30.0F);
    }
  }
  std::vector<Label> pruned;
  const ExpansionSummary a = AlphaExpansion(energy, pruned, {.max_sweeps = 5});
  for (std::size_t k = 1; k < a.energy_after_move.size(); ++k) {
    ASSERT_LE(a.energy_after_move[k], a.energy_after_move[k - 1]);
  }
  EXPECT_LT(a.final_energy, a.initial_energy);

  std::vector<Label> full;
  const ExpansionSummary b =
      AlphaExpansion(energy, full, {.max_sweeps = 5, .prune_dominated_nodes = false});
  // Both runs solve every move exactly; with continuous random costs ties are improbable, so
  // the two sequences of moves agree up to float rounding of the cut.
  EXPECT_NEAR(a.final_energy, b.final_energy, 1e-4 * std::abs(b.final_energy));
  EXPECT_LT(a.graph_nodes, b.graph_nodes);

  std::vector<Label> single_hub;
  const ExpansionSummary c = AlphaExpansion(energy, single_hub, {.max_sweeps = 5, .hub_degree = 0});
  EXPECT_NEAR(a.final_energy, c.final_energy, 1e-4 * std::abs(c.final_energy));

  // Dominance pruning stays exact with class-weighted Potts (its bound uses the largest d).
  Energy weighted = energy;
  const std::vector<float> costs = {1.0F, 0.2F, 1.6F, 0.0F, 0.7F};
  weighted.SetBoundaryCosts(costs);
  std::vector<Label> weighted_pruned;
  std::vector<Label> weighted_full;
  const ExpansionSummary wa = AlphaExpansion(weighted, weighted_pruned, {.max_sweeps = 5});
  const ExpansionSummary wb =
      AlphaExpansion(weighted, weighted_full, {.max_sweeps = 5, .prune_dominated_nodes = false});
  EXPECT_LT(wa.final_energy, wa.initial_energy);
  EXPECT_NEAR(wa.final_energy, wb.final_energy, 1e-4 * std::abs(wb.final_energy));
  EXPECT_LT(wa.graph_nodes, wb.graph_nodes);

  // Label pruning: unaries are 0/1 plus unit noise, so a margin of 2 keeps the true label a
  // candidate at almost every node.
  for (const float margin : {1.0F, 2.0F}) {
    std::vector<Label> pruned_labels;
    const ExpansionSummary d =
        AlphaExpansion(energy, pruned_labels, {.max_sweeps = 5, .candidate_margin = margin});
    for (std::size_t k = 1; k < d.energy_after_move.size(); ++k) {
      ASSERT_LE(d.energy_after_move[k], d.energy_after_move[k - 1]);
    }
    const double excess = (d.final_energy - a.final_energy) / std::abs(a.final_energy);
    std::printf("grid, margin %.0f: energy %+.3f %% over exact, %lld vs %lld graph nodes\n", margin,
                100.0 * excess, d.graph_nodes, a.graph_nodes);
    EXPECT_LT(d.graph_nodes, a.graph_nodes);
    // Measured: +0.000 % for both margins (+0.69 % at margin 1 before clique members became
    // candidates for their dominant label).
    EXPECT_LT(excess, 1e-3);
  }
}

TEST(AlphaExpansionTest, CandidateListsWithEveryLabelAreExactExpansion) {
  // A finite margin above every unary spread takes the candidate-list path with all labels in
  // it; it must reproduce exact expansion move for move.
  std::mt19937 rng(13);
  for (int trial = 0; trial < 100; ++trial) {
    const Energy energy = MakeRandomEnergy({.nodes = 9,
                                            .labels = 4,
                                            .cliques = 3,
                                            .unary_scale = trial % 2 == 0 ? 1.0F : 8.0F,
                                            .class_weighted = trial % 4 >= 2},
                                           rng);
    std::vector<Label> exact;
    std::vector<Label> listed;
    const ExpansionSummary a = AlphaExpansion(energy, exact, {.max_sweeps = 5});
    const ExpansionSummary b =
        AlphaExpansion(energy, listed, {.max_sweeps = 5, .candidate_margin = 1e30F});
    ASSERT_EQ(exact, listed) << "trial " << trial;
    ASSERT_EQ(a.energy_after_move, b.energy_after_move);
  }
}

TEST(AlphaExpansionTest, LabelPruningNeverRaisesTheEnergyAndStaysNearExact) {
  std::mt19937 rng(17);
  const std::vector<float> margins = {0.0F, 0.5F, 1.0F, 2.0F};
  std::vector<double> worst(margins.size(), 0.0);
  std::vector<double> total(margins.size(), 0.0);
  double total_exact = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const Energy energy = MakeRandomEnergy(
        {.nodes = 9, .labels = 4, .edges = 16, .cliques = 3, .nonnegative_unaries = true}, rng);
    std::vector<Label> exact;
    const ExpansionSummary a = AlphaExpansion(energy, exact, {.max_sweeps = 10});
    total_exact += a.final_energy;
    for (std::size_t m = 0; m < margins.size(); ++m) {
      std::vector<Label> pruned;
      const ExpansionSummary b =
          AlphaExpansion(energy, pruned, {.max_sweeps = 10, .candidate_margin = margins[m]});
      ASSERT_LE(b.final_energy, b.initial_energy + 1e-9);
      for (std::size_t k = 1; k < b.energy_after_move.size(); ++k) {
        ASSERT_LE(b.energy_after_move[k], b.energy_after_move[k - 1]);
      }
      ASSERT_NEAR(b.final_energy, energy.Evaluate(pruned), 1e-9);
      // The tracked energy, a sum of exact move deltas, agrees with a full evaluation.
      ASSERT_NEAR(b.energy_after_move.back(), b.final_energy, 1e-9 * std::abs(b.final_energy));
      worst[m] = std::max(worst[m], b.final_energy - a.final_energy);
      total[m] += b.final_energy;
    }
  }
  std::vector<double> excess(margins.size());
  for (std::size_t m = 0; m < margins.size(); ++m) {
    excess[m] = total[m] / total_exact - 1.0;
    std::printf("margin %.1f: energy %+.2f %% over exact expansion in total, worst %+.3f\n",
                margins[m], 100.0 * excess[m], worst[m]);
  }
  // Measured: +26 %, +22 %, +11 %, 0 % (margin 2 spans the unaries' whole range [0, 2], so
  // every label is a candidate). These random graphs with cliques over random node sets pull
  // labels far from the unary argmin, unlike images; the bounds only guard the trend.
  EXPECT_LT(excess[0], 0.4);
  EXPECT_LT(excess[2], 0.2);
  EXPECT_LT(excess[2], excess[0]);
  EXPECT_NEAR(excess[3], 0.0, 1e-12);
  EXPECT_NEAR(worst[3], 0.0, 1e-9);
}

TEST(AlphaExpansionTest, PrunedLabelsStillMoveBoundaries) {
  // A chain 0..19 whose unaries prefer label 0 on the left half and 2 on the right half, with
  // label 1 never close to any node's best unary: margin 0 makes 1 nobody's candidate, so the
  // chain must keep labels {0, 2}; and a boundary moves under pairwise pull: node 10 prefers 2
  // only slightly while its neighbour 9 sits at 0 behind a heavy edge.
  Energy energy(20, 3);
  for (int i = 0; i < 20; ++i) {
    auto u = energy.unary(i);
    u[0] = i < 10 ? 0.0F : 1.0F;
    u[1] = 5.0F;
    u[2] = i < 10 ? 1.0F : 0.0F;
    if (i + 1 < 20) energy.AddPottsEdge(i, i + 1, i == 9 ? 0.5F : 0.1F);
  }
  energy.unary(10)[0] = 0.2F;  // 10 prefers 2 by 0.2 < the 0.5 - 0.1 the 9-10 edge saves
  std::vector<Label> labels;
  const ExpansionSummary exact = AlphaExpansion(energy, labels, {.max_sweeps = 5});
  std::vector<Label> pruned;
  const ExpansionSummary b =
      AlphaExpansion(energy, pruned, {.max_sweeps = 5, .candidate_margin = 0.0F});
  EXPECT_EQ(pruned, labels);
  EXPECT_EQ(pruned[10], 0);
  EXPECT_DOUBLE_EQ(b.final_energy, exact.final_energy);
  EXPECT_EQ(std::count(pruned.begin(), pruned.end(), 1), 0);
}

TEST(AlphaExpansionTest, RejectsBadInput) {
  Energy energy(3, 2);
  EXPECT_THROW(energy.AddPottsEdge(0, 3, 1.0F), std::invalid_argument);
  EXPECT_THROW(energy.AddPottsEdge(1, 1, 1.0F), std::invalid_argument);
  EXPECT_THROW(energy.AddPottsEdge(0, 1, -1.0F), std::invalid_argument);
  EXPECT_THROW(energy.AddPottsEdge(0, 1, std::numeric_limits<float>::quiet_NaN()),
               std::invalid_argument);
  const std::vector<int> nodes = {0, 1};
  const std::vector<float> one_weight = {1.0F};
  EXPECT_THROW(energy.AddRobustPn(nodes, 1.0F, 1.0F, one_weight), std::invalid_argument);
  EXPECT_THROW(energy.AddRobustPn(nodes, 1.0F, 0.0F), std::invalid_argument);
  const std::vector<float> three_costs = {1.0F, 1.0F, 1.0F};
  const std::vector<float> negative_cost = {1.0F, -0.5F};
  EXPECT_THROW(energy.SetBoundaryCosts(three_costs), std::invalid_argument);
  EXPECT_THROW(energy.SetBoundaryCosts(negative_cost), std::invalid_argument);
  std::vector<Label> wrong_size(2, 0);
  EXPECT_THROW(energy.Evaluate(wrong_size), std::invalid_argument);
  EXPECT_THROW(AlphaExpansion(energy, wrong_size), std::exception);
  std::vector<Label> labels;
  EXPECT_THROW(AlphaExpansion(energy, labels, {.max_sweeps = 0}), std::exception);
  EXPECT_THROW(AlphaExpansion(energy, labels, {.candidate_margin = -1.0F}), std::exception);
  EXPECT_THROW(
      AlphaExpansion(energy, labels, {.candidate_margin = std::numeric_limits<float>::quiet_NaN()}),
      std::exception);
}

TEST(EnergyTest, RobustPnCostIsLinearThenTruncated) {
  Energy energy(6, 3);
  const std::vector<int> all = {0, 1, 2, 3, 4, 5};
  energy.AddRobustPn(all, 3.0F, 2.0F);  // slope 1.5 per disagreeing node, saturates at 2
  std::vector<Label> x(6, 1);
  EXPECT_DOUBLE_EQ(energy.Evaluate(x), 0.0);
  x[0] = 0;
  EXPECT_DOUBLE_EQ(energy.Evaluate(x), 1.5);
  x[1] = 2;
  EXPECT_DOUBLE_EQ(energy.Evaluate(x), 3.0);
  x[2] = 0;
  EXPECT_DOUBLE_EQ(energy.Evaluate(x), 3.0);
}

TEST(EnergyTest, ClassWeightedPottsCostsTheMeanOfTheTwoLabelsCosts) {
  Energy energy(3, 3);
  energy.AddPottsEdge(0, 1, 2.0F);
  energy.AddPottsEdge(1, 2, 1.0F);
  const std::vector<Label> x = {0, 1, 2};
  EXPECT_DOUBLE_EQ(energy.Evaluate(x), 3.0);  // plain Potts: every boundary costs its weight
  EXPECT_FLOAT_EQ(energy.MaxDistance(), 1.0F);
  const std::vector<float> costs = {1.0F, 0.0F, 0.5F};
  energy.SetBoundaryCosts(costs);
  // 2 (1 + 0) / 2 + 1 (0 + 0.5) / 2
  EXPECT_DOUBLE_EQ(energy.Evaluate(x), 1.25);
  EXPECT_FLOAT_EQ(energy.Distance(2, 2), 0.0F);
  EXPECT_FLOAT_EQ(energy.MaxDistance(), 0.75F);
}

}  // namespace
}  // namespace semap::crf
