#include "octree/octree_crf.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "core/error.h"
#include "octree/octree_internal.h"

namespace semap {

using octree_detail::kFreeLabel;
using octree_detail::kNoLabel;
using octree_detail::SemanticNode;
using octree_detail::SemanticTree;

void OctreeCrfOptions::Check() const {
  if (clique_depths.empty()) throw Error("octree CRF: no clique depths");
  for (int depth : clique_depths) {
    if (depth < 1 || depth > 15) {
      throw Error("octree CRF: clique depth " + std::to_string(depth) + " outside [1, 15]");
    }
  }
  if (!(gamma_per_leaf > 0)) throw Error("octree CRF: gamma_per_leaf must be > 0");
  if (!(truncation_ratio > 0 && truncation_ratio <= 0.5)) {
    throw Error("octree CRF: truncation_ratio must be in (0, 0.5]");
  }
  if (!(score_weight >= 0)) throw Error("octree CRF: score_weight must be >= 0");
  if (!(unlabelled_margin > 0)) {
    throw Error("octree CRF: unlabelled_margin must be > 0");
  }
  if (!(score_prior > 0)) throw Error("octree CRF: score_prior must be > 0");
  expansion.Check();
}

nlohmann::json OctreeCrfSummary::ToJson() const {
  return {{"variables", variables},
          {"cliques", cliques},
          {"labelled_before_pct", labelled_before_pct},
          {"labelled_after_pct", labelled_after_pct},
          {"freed", freed},
          {"energy_initial", expansion.initial_energy},
          {"energy_final", expansion.final_energy},
          {"sweeps", expansion.sweeps},
          {"seconds", expansion.seconds}};
}

OctreeCrfSummary RunOctreeCrf(SemanticOctree& octree, const OctreeCrfOptions& options,
                              Progress& progress) {
  options.Check();
  const int k = octree.num_classes();
  if (options.unlabelled_margin >= std::log(k)) {
    throw Error("octree CRF: unlabelled_margin " + std::to_string(options.unlabelled_margin) +
                " must be below log " + std::to_string(k) + " (the cost of a uniform class)");
  }
  const float unlabelled_cost = static_cast<float>(std::log(k) - options.unlabelled_margin);
  const int free_label = k, unlabelled = k + 1;
  octree.UpdateInner();
  SemanticTree& tree = octree.tree();
  const int max_depth = static_cast<int>(tree.getTreeDepth());

  struct Variable {
    SemanticNode* node;
    octomap::OcTreeKey key;
    int depth;
  };
  std::vector<Variable> variables;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (tree.isNodeOccupied(*it)) {
      variables.push_back({&*it, it.getKey(), static_cast<int>(it.getDepth())});
    }
  }
  OctreeCrfSummary summary;
  summary.variables = static_cast<std::int64_t>(variables.size());
  const int n = static_cast<int>(variables.size());
  crf::Energy energy(n, k + 2);

  // Probabilities are kept away from 0 and 1 so that every cost stays finite.
  auto cost = [](double p) { return static_cast<float>(-std::log(std::clamp(p, 1e-4, 1 - 1e-4))); };
  const double w = options.score_weight;
  for (int i = 0; i < n; ++i) {
    const SemanticNode& node = *variables[i].node;
    const double p = node.getOccupancy();
    auto unary = energy.unary(i);
    unary[free_label] = cost(1 - p);
    const float occupied = cost(p);
    double total = 0;
    if (node.block != 0) {
      for (int l = 0; l < k; ++l) total += tree.Block(node)[l] / 255.0;
    }
    // The class terms are relative to the leaf's best choice, so that its occupancy alone
    // decides between free and occupied (a leaf seen once must not turn free because its
    // class is uncertain).
    float best = unlabelled_cost;
    for (int l = 0; l < k; ++l) {
      const double points = node.block != 0 ? tree.Block(node)[l] / 255.0 : 0.0;
      unary[l] = cost((points + options.score_prior / k) / (total + options.score_prior));
      best = std::min(best, unary[l]);
    }
    for (int l = 0; l < k; ++l) unary[l] = occupied + static_cast<float>(w) * (unary[l] - best);
    unary[unlabelled] = occupied + static_cast<float>(w) * (unlabelled_cost - best);
  }

  // Group the leaves under each internal node at the clique depths.
  for (int depth : options.clique_depths) {
    const int shift = max_depth - depth;
    std::unordered_map<std::uint64_t, std::vector<int>> groups;
    for (int i = 0; i < n; ++i) {
      if (variables[i].depth <= depth) continue;  // pruned space as large as the clique node
      const octomap::OcTreeKey& key = variables[i].key;
      const std::uint64_t id = (static_cast<std::uint64_t>(key[0] >> shift) << 32) |
                               (static_cast<std::uint64_t>(key[1] >> shift) << 16) |
                               static_cast<std::uint64_t>(key[2] >> shift);
      groups[id].push_back(i);
    }
    for (const auto& [id, members] : groups) {
      if (members.size() < 2) continue;
      const auto size = static_cast<float>(members.size());
      energy.AddRobustPn(members, static_cast<float>(options.gamma_per_leaf) * size,
                         static_cast<float>(options.truncation_ratio) * size);
      ++summary.cliques;
    }
  }

  std::vector<crf::Label> labels = energy.UnaryArgmin();
  auto labelled_pct = [&] {
    const auto count = std::count_if(labels.begin(), labels.end(), [k](int l) { return l < k; });
    return n > 0 ? 100.0 * static_cast<double>(count) / n : 0.0;
  };
  summary.labelled_before_pct = labelled_pct();
  summary.expansion = crf::AlphaExpansion(energy, labels, options.expansion, progress);
  summary.labelled_after_pct = labelled_pct();

  for (int i = 0; i < n; ++i) {
    SemanticNode& node = *variables[i].node;
    const int label = labels[i];
    summary.freed += label == free_label;
    if (label == unlabelled && node.block == 0) continue;
    const std::uint16_t word = label == unlabelled   ? kNoLabel
                               : label == free_label ? kFreeLabel
                                                     : static_cast<std::uint16_t>(label);
    // Only leaves at the finest level carry blocks (octree_internal.h); coarser (pruned)
    // occupied leaves never received points of their own and stay unlabelled.
    if (variables[i].depth == max_depth) tree.EnsureBlock(node)[k] = word;
  }
  octree.set_crf_labels(true);
  return summary;
}

}  // namespace semap
