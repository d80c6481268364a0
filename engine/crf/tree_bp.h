#pragma once
// Exact belief propagation on a tree (or forest) of Potts edges: sum-product marginals and
// max-product (min-sum) MAP of the distribution p(x) ~ exp(-E(x)) for a crf::Energy without
// higher-order cliques whose edges form a forest. Potts messages cost O(L) each, so a pass is
// O(n L). Evidence (a node whose label is known or predicted from an earlier frame) enters as
// its unary.

#include <vector>

#include "crf/energy.h"

namespace semap::crf {

struct TreeBpResult {
  /// Node-major marginals p(x_i = l): marginals[i * num_labels + l] (sum-product only).
  std::vector<float> marginals;
  /// The MAP labelling (max-product only).
  std::vector<Label> labels;
  /// log Z of the whole forest (sum-product only), for tests and model comparison.
  double log_partition = 0.0;
};

/// Sum-product: exact marginals. Throws std::invalid_argument when the edges contain a cycle,
/// repeat an edge, or the energy has Robust P^N cliques.
TreeBpResult TreeMarginals(const Energy& energy);

/// Max-product: an exact minimiser of E. Same preconditions as TreeMarginals.
TreeBpResult TreeMap(const Energy& energy);

}  // namespace semap::crf
