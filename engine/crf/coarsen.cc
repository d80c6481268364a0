#include "crf/coarsen.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>

namespace semap::crf {

Energy CoarsenEnergy(const Energy& fine, std::span<const std::uint32_t> group, int num_groups) {
  if (group.size() != static_cast<std::size_t>(fine.num_nodes()) || num_groups < 0) {
    throw std::invalid_argument("crf::CoarsenEnergy: " + std::to_string(group.size()) +
                                " group ids for " + std::to_string(fine.num_nodes()) + " nodes");
  }
  for (const std::uint32_t g : group) {
    if (g >= static_cast<std::uint32_t>(num_groups)) {
      throw std::invalid_argument("crf::CoarsenEnergy: group " + std::to_string(g) +
                                  " outside [0, " + std::to_string(num_groups) + ")");
    }
  }
  const int labels = fine.num_labels();
  Energy coarse(num_groups, labels);
  coarse.SetBoundaryCosts(fine.boundary_costs());
  for (int i = 0; i < fine.num_nodes(); ++i) {
    const auto from = fine.unary(i);
    const auto to = coarse.unary(static_cast<int>(group[i]));
    for (int l = 0; l < labels; ++l) to[l] += from[l];
  }

  // Edges between groups, bucketed by their smaller group (a counting sort), then summed per
  // pair within each bucket: a group of a grid has a handful of neighbours.
  struct Half {
    std::uint32_t other;
    float weight;
  };
  std::vector<std::uint32_t> begin(static_cast<std::size_t>(num_groups) + 1, 0);
  for (const PottsEdge& e : fine.edges()) {
    const std::uint32_t a = group[e.i], b = group[e.j];
    if (a != b) ++begin[std::min(a, b) + 1];
  }
  std::partial_sum(begin.begin(), begin.end(), begin.begin());
  std::vector<Half> halves(begin.back());
  std::vector<std::uint32_t> fill(begin.begin(), begin.end() - 1);
  for (const PottsEdge& e : fine.edges()) {
    const std::uint32_t a = group[e.i], b = group[e.j];
    if (a != b) halves[fill[std::min(a, b)]++] = {std::max(a, b), e.weight};
  }
  coarse.ReserveEdges(halves.size());
  for (int g = 0; g < num_groups; ++g) {
    const auto first = halves.begin() + begin[g], last = halves.begin() + begin[g + 1];
    std::sort(first, last, [](const Half& x, const Half& y) { return x.other < y.other; });
    for (auto it = first; it != last;) {
      double sum = 0.0;
      const std::uint32_t other = it->other;
      for (; it != last && it->other == other; ++it) sum += it->weight;
      coarse.AddPottsEdge(g, static_cast<int>(other), static_cast<float>(sum));
    }
  }

  // Cliques: members merged per group, their weights summed.
  std::vector<int> slot(num_groups, -1);
  std::vector<int> nodes;
  std::vector<float> weights;
  for (const RobustPnClique& c : fine.cliques()) {
    nodes.clear();
    weights.clear();
    const auto members = fine.clique_nodes(c);
    const auto member_weights = fine.clique_weights(c);
    for (std::size_t k = 0; k < members.size(); ++k) {
      const std::uint32_t g = group[members[k]];
      if (slot[g] < 0) {
        slot[g] = static_cast<int>(nodes.size());
        nodes.push_back(static_cast<int>(g));
        weights.push_back(0.0F);
      }
      weights[slot[g]] += member_weights[k];
    }
    for (const int g : nodes) slot[g] = -1;
    // One group: constant on the restricted labellings, and AddRobustPn drops it.
    coarse.AddRobustPn(nodes, c.gamma_max, c.truncation, weights);
  }
  return coarse;
}

std::vector<std::uint32_t> GridBlocks(int width, int height) {
  if (width < 0 || height < 0) throw std::invalid_argument("crf::GridBlocks: negative size");
  const int coarse_width = (width + 1) / 2;
  std::vector<std::uint32_t> group(static_cast<std::size_t>(width) * height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      group[static_cast<std::size_t>(y) * width + x] =
          static_cast<std::uint32_t>((y / 2) * coarse_width + x / 2);
    }
  }
  return group;
}

}  // namespace semap::crf
