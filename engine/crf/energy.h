#pragma once
// A pairwise + higher-order discrete energy over an arbitrary node set, the shared model of every
// CRF in Semap (image grid, overhead map, mesh vertices, octree leaves):
//
//   E(x) = sum_i U_i(x_i) + sum_(i,j) w_ij d(x_i, x_j) + sum_c psi_c(x_c)
//
// with unary tables U (node-major, num_labels costs per node), Potts edges of weight w_ij >= 0,
// the class-weighted Potts distance
//
//   d(a, b) = [a != b] (lambda_a + lambda_b) / 2      (lambda_l >= 0 per label, 1 by default),
//
// a metric (so alpha-expansion moves stay exact) that lets a label's boundaries cost less than
// others' (thin classes, such as poles, are then not smoothed away), and Robust P^N cliques
// (Kohli, Ladicky, Torr, IJCV 2009)
//
//   psi_c(x_c) = min( gamma_max, min_l (gamma_max / Q) * N_l(x_c) ),
//   N_l(x_c)   = sum_{i in c, x_i != l} v_i    (v_i >= 0 per-node weights, 1 by default),
//
// a cost that grows linearly with the weight of the nodes disagreeing with the clique's
// dominant label and saturates at gamma_max once that weight reaches the truncation Q. Q must be
// at most half the clique's total weight (the condition under which alpha-expansion moves stay
// exactly solvable by one graph cut).

#include <cstdint>
#include <span>
#include <vector>

namespace semap::crf {

using Label = std::int32_t;

/// One Robust P^N clique, stored by Energy; `begin`/`end` index Energy's clique node arrays.
struct RobustPnClique {
  std::uint32_t begin = 0;
  std::uint32_t end = 0;
  float gamma_max = 0.0F;   ///< cost of a fully inconsistent clique (>= 0)
  float truncation = 0.0F;  ///< Q: disagreeing weight at which the cost saturates (> 0)
  float total_weight = 0.0F;
};

/// A Potts edge between two distinct nodes.
struct PottsEdge {
  std::uint32_t i = 0;
  std::uint32_t j = 0;
  float weight = 0.0F;
};

class Energy {
 public:
  Energy(int num_nodes, int num_labels);

  int num_nodes() const { return num_nodes_; }
  int num_labels() const { return num_labels_; }

  /// The num_labels unary costs of one node (finite, any sign).
  std::span<float> unary(int node) {
    return {unaries_.data() + static_cast<std::size_t>(node) * num_labels_,
            static_cast<std::size_t>(num_labels_)};
  }
  std::span<const float> unary(int node) const {
    return {unaries_.data() + static_cast<std::size_t>(node) * num_labels_,
            static_cast<std::size_t>(num_labels_)};
  }
  /// All unaries, node-major: unaries()[node * num_labels + label].
  std::span<float> unaries() { return unaries_; }
  std::span<const float> unaries() const { return unaries_; }

  void ReserveEdges(std::size_t count) { edges_.reserve(count); }
  /// Adds a Potts edge; a zero weight is dropped. Throws std::invalid_argument for bad indices,
  /// i == j or a negative or non-finite weight.
  void AddPottsEdge(int i, int j, float weight);

  /// Adds a Robust P^N clique over `nodes` (distinct). `weights` is empty (every node weighs 1)
  /// or one non-negative weight per node. `truncation` Q is clamped to half the total weight.
  /// Throws std::invalid_argument for bad indices, sizes or parameters.
  void AddRobustPn(std::span<const int> nodes, float gamma_max, float truncation,
                   std::span<const float> weights = {});

  /// Sets the boundary cost lambda_l of every label (num_labels values, finite and >= 0; empty =
  /// 1 for every label, plain Potts). Throws std::invalid_argument otherwise.
  void SetBoundaryCosts(std::span<const float> costs);
  /// lambda per label; empty when every label's is 1.
  std::span<const float> boundary_costs() const { return boundary_costs_; }
  /// d(a, b) above.
  float Distance(Label a, Label b) const {
    if (a == b) return 0.0F;
    return boundary_costs_.empty() ? 1.0F : 0.5F * (boundary_costs_[a] + boundary_costs_[b]);
  }
  /// The largest d(a, b) over all pairs of labels.
  float MaxDistance() const;

  std::span<const PottsEdge> edges() const { return edges_; }
  std::span<const RobustPnClique> cliques() const { return cliques_; }
  std::span<const std::uint32_t> clique_nodes(const RobustPnClique& c) const {
    return {clique_nodes_.data() + c.begin, clique_nodes_.data() + c.end};
  }
  std::span<const float> clique_weights(const RobustPnClique& c) const {
    return {clique_weights_.data() + c.begin, clique_weights_.data() + c.end};
  }

  /// E(x) in double precision; `labels` has one label in [0, num_labels) per node.
  double Evaluate(std::span<const Label> labels) const;

  /// The three parts of E(x), for reports.
  struct Parts {
    double unary = 0.0;
    double pairwise = 0.0;
    double higher_order = 0.0;
    double total() const { return unary + pairwise + higher_order; }
  };
  Parts EvaluateParts(std::span<const Label> labels) const;

  /// The cost of one clique under `labels`.
  double CliqueCost(const RobustPnClique& clique, std::span<const Label> labels) const;

  /// The label minimising each node's unary alone.
  std::vector<Label> UnaryArgmin() const;

 private:
  int num_nodes_;
  int num_labels_;
  std::vector<float> unaries_;
  std::vector<float> boundary_costs_;
  std::vector<PottsEdge> edges_;
  std::vector<RobustPnClique> cliques_;
  std::vector<std::uint32_t> clique_nodes_;
  std::vector<float> clique_weights_;
};

}  // namespace semap::crf
