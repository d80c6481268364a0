#include "crf/energy.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

namespace semap::crf {

namespace {

void CheckNode(int node, int num_nodes) {
  if (node < 0 || node >= num_nodes) {
    throw std::invalid_argument("crf::Energy: node " + std::to_string(node) + " outside [0, " +
                                std::to_string(num_nodes) + ")");
  }
}

}  // namespace

Energy::Energy(int num_nodes, int num_labels)
    : num_nodes_(num_nodes),
      num_labels_(num_labels),
      unaries_(static_cast<std::size_t>(std::max(num_nodes, 0)) * std::max(num_labels, 0), 0.0F) {
  if (num_nodes < 0 || num_labels < 1) {
    throw std::invalid_argument("crf::Energy: needs num_nodes >= 0 and num_labels >= 1");
  }
}

void Energy::AddPottsEdge(int i, int j, float weight) {
  CheckNode(i, num_nodes_);
  CheckNode(j, num_nodes_);
  if (i == j) throw std::invalid_argument("crf::Energy: Potts edge from a node to itself");
  if (!std::isfinite(weight) || weight < 0.0F) {
    throw std::invalid_argument("crf::Energy: Potts weight must be finite and >= 0");
  }
  if (weight == 0.0F) return;
  edges_.push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j), weight});
}

void Energy::SetBoundaryCosts(std::span<const float> costs) {
  if (!costs.empty() && costs.size() != static_cast<std::size_t>(num_labels_)) {
    throw std::invalid_argument("crf::Energy: " + std::to_string(costs.size()) +
                                " boundary costs for " + std::to_string(num_labels_) + " labels");
  }
  for (const float c : costs) {
    if (!std::isfinite(c) || c < 0.0F) {
      throw std::invalid_argument("crf::Energy: boundary costs must be finite and >= 0");
    }
  }
  boundary_costs_.assign(costs.begin(), costs.end());
}

float Energy::MaxDistance() const {
  if (boundary_costs_.empty()) return num_labels_ > 1 ? 1.0F : 0.0F;
  std::vector<float> sorted = boundary_costs_;
  if (sorted.size() < 2) return 0.0F;
  std::partial_sort(sorted.begin(), sorted.begin() + 2, sorted.end(), std::greater<>());
  return 0.5F * (sorted[0] + sorted[1]);
}

void Energy::AddRobustPn(std::span<const int> nodes, float gamma_max, float truncation,
                         std::span<const float> weights) {
  if (!weights.empty() && weights.size() != nodes.size()) {
    throw std::invalid_argument("crf::Energy: Robust P^N needs one weight per node");
  }
  if (!std::isfinite(gamma_max) || gamma_max < 0.0F || !std::isfinite(truncation) ||
      truncation <= 0.0F) {
    throw std::invalid_argument("crf::Energy: Robust P^N needs gamma_max >= 0 and Q > 0");
  }
  RobustPnClique clique;
  clique.begin = static_cast<std::uint32_t>(clique_nodes_.size());
  double total = 0.0;
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    CheckNode(nodes[k], num_nodes_);
    const float w = weights.empty() ? 1.0F : weights[k];
    if (!std::isfinite(w) || w < 0.0F) {
      throw std::invalid_argument("crf::Energy: Robust P^N node weights must be finite and >= 0");
    }
    clique_nodes_.push_back(static_cast<std::uint32_t>(nodes[k]));
    clique_weights_.push_back(w);
    total += w;
  }
  clique.end = static_cast<std::uint32_t>(clique_nodes_.size());
  clique.gamma_max = gamma_max;
  clique.total_weight = static_cast<float>(total);
  clique.truncation = std::min(truncation, clique.total_weight * 0.5F);
  if (clique.end - clique.begin < 2 || gamma_max == 0.0F || clique.truncation <= 0.0F) {
    // A clique of one node, or one that costs nothing, never changes the minimiser.
    clique_nodes_.resize(clique.begin);
    clique_weights_.resize(clique.begin);
    return;
  }
  cliques_.push_back(clique);
}

double Energy::CliqueCost(const RobustPnClique& clique, std::span<const Label> labels) const {
  // N_l = total - (weight of nodes at l); the cheapest label is the one of largest weight.
  thread_local std::vector<double> weight_at;
  weight_at.assign(num_labels_, 0.0);
  const auto nodes = clique_nodes(clique);
  const auto weights = clique_weights(clique);
  for (std::size_t k = 0; k < nodes.size(); ++k) weight_at[labels[nodes[k]]] += weights[k];
  const double best = *std::max_element(weight_at.begin(), weight_at.end());
  const double disagreeing = clique.total_weight - best;
  return std::min<double>(clique.gamma_max, clique.gamma_max / clique.truncation * disagreeing);
}

Energy::Parts Energy::EvaluateParts(std::span<const Label> labels) const {
  if (labels.size() != static_cast<std::size_t>(num_nodes_)) {
    throw std::invalid_argument("crf::Energy: labelling has the wrong number of nodes");
  }
  Parts parts;
  for (int i = 0; i < num_nodes_; ++i) {
    const Label l = labels[i];
    if (l < 0 || l >= num_labels_) throw std::invalid_argument("crf::Energy: label out of range");
    parts.unary += unary(i)[l];
  }
  for (const PottsEdge& e : edges_) {
    parts.pairwise += static_cast<double>(e.weight) * Distance(labels[e.i], labels[e.j]);
  }
  for (const RobustPnClique& c : cliques_) parts.higher_order += CliqueCost(c, labels);
  return parts;
}

double Energy::Evaluate(std::span<const Label> labels) const {
  return EvaluateParts(labels).total();
}

std::vector<Label> Energy::UnaryArgmin() const {
  std::vector<Label> labels(num_nodes_);
  for (int i = 0; i < num_nodes_; ++i) {
    const auto u = unary(i);
    labels[i] = static_cast<Label>(std::min_element(u.begin(), u.end()) - u.begin());
  }
  return labels;
}

}  // namespace semap::crf
