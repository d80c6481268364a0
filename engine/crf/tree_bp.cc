#include "crf/tree_bp.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace semap::crf {

namespace {

// The forest as BFS orders from one root per component, with each node's parent edge.
struct Forest {
  std::vector<int> order;   // parents before children
  std::vector<int> parent;  // -1 for roots
  std::vector<float> parent_weight;
};

Forest BuildForest(const Energy& energy) {
  if (!energy.cliques().empty()) {
    throw std::invalid_argument("tree BP: the energy has Robust P^N cliques");
  }
  if (!energy.boundary_costs().empty()) {
    throw std::invalid_argument("tree BP: the energy has class-weighted Potts edges");
  }
  const int n = energy.num_nodes();
  std::vector<int> root(n);
  std::iota(root.begin(), root.end(), 0);
  auto find = [&](int a) {
    while (root[a] != a) a = root[a] = root[root[a]];
    return a;
  };
  std::vector<int> degree(n + 1, 0);
  for (const PottsEdge& e : energy.edges()) {
    const int a = find(static_cast<int>(e.i));
    const int b = find(static_cast<int>(e.j));
    if (a == b) throw std::invalid_argument("tree BP: the edges contain a cycle");
    root[a] = b;
    ++degree[e.i + 1];
    ++degree[e.j + 1];
  }
  std::partial_sum(degree.begin(), degree.end(), degree.begin());
  std::vector<int> neighbour(degree[n]);
  std::vector<float> weight(degree[n]);
  std::vector<int> fill(degree.begin(), degree.end() - 1);
  for (const PottsEdge& e : energy.edges()) {
    neighbour[fill[e.i]] = static_cast<int>(e.j);
    weight[fill[e.i]++] = e.weight;
    neighbour[fill[e.j]] = static_cast<int>(e.i);
    weight[fill[e.j]++] = e.weight;
  }

  Forest forest;
  forest.parent.assign(n, -2);  // -2 = not reached yet
  forest.parent_weight.assign(n, 0.0F);
  forest.order.reserve(n);
  for (int r = 0; r < n; ++r) {
    if (forest.parent[r] != -2) continue;
    forest.parent[r] = -1;
    std::size_t head = forest.order.size();
    forest.order.push_back(r);
    while (head < forest.order.size()) {
      const int i = forest.order[head++];
      for (int k = degree[i]; k < degree[i + 1]; ++k) {
        const int j = neighbour[k];
        if (j == forest.parent[i]) continue;
        forest.parent[j] = i;
        forest.parent_weight[j] = weight[k];
        forest.order.push_back(j);
      }
    }
  }
  return forest;
}

// Message of a Potts edge of weight w in the energy domain, from a node whose cavity energy is
// h (over its labels) to a neighbour: sum-product m(b) = -log sum_a exp(-h(a) - w[a != b]), or
// min-sum m(b) = min(h(b), min_a h(a) + w).
void PottsMessage(const double* h, int labels, double w, bool sum_product, double* m) {
  const double h_min = *std::min_element(h, h + labels);
  if (!sum_product) {
    for (int b = 0; b < labels; ++b) m[b] = std::min(h[b], h_min + w);
    return;
  }
  double s = 0.0;
  for (int a = 0; a < labels; ++a) s += std::exp(h_min - h[a]);
  const double keep = std::exp(-w);
  for (int b = 0; b < labels; ++b) {
    m[b] = h_min - std::log(keep * s + (1.0 - keep) * std::exp(h_min - h[b]));
  }
}

// Upward pass: belief[i] = U_i + sum of the messages from i's children; up[i] = i's message to
// its parent.
void UpwardPass(const Energy& energy, const Forest& forest, bool sum_product,
                std::vector<double>& belief, std::vector<double>& up) {
  const int labels = energy.num_labels();
  const int n = energy.num_nodes();
  belief.resize(static_cast<std::size_t>(n) * labels);
  up.assign(static_cast<std::size_t>(n) * labels, 0.0);
  for (int i = 0; i < n; ++i) {
    const auto u = energy.unary(i);
    std::copy(u.begin(), u.end(), belief.begin() + static_cast<std::size_t>(i) * labels);
  }
  for (auto it = forest.order.rbegin(); it != forest.order.rend(); ++it) {
    const int i = *it;
    const int p = forest.parent[i];
    if (p < 0) continue;
    double* m = up.data() + static_cast<std::size_t>(i) * labels;
    PottsMessage(belief.data() + static_cast<std::size_t>(i) * labels, labels,
                 forest.parent_weight[i], sum_product, m);
    double* bp = belief.data() + static_cast<std::size_t>(p) * labels;
    for (int l = 0; l < labels; ++l) bp[l] += m[l];
  }
}

double LogSumExpNegative(const double* h, int labels) {
  const double h_min = *std::min_element(h, h + labels);
  double s = 0.0;
  for (int a = 0; a < labels; ++a) s += std::exp(h_min - h[a]);
  return -h_min + std::log(s);
}

}  // namespace

TreeBpResult TreeMarginals(const Energy& energy) {
  const Forest forest = BuildForest(energy);
  const int labels = energy.num_labels();
  std::vector<double> belief;
  std::vector<double> up;
  UpwardPass(energy, forest, true, belief, up);

  TreeBpResult result;
  for (const int i : forest.order) {
    if (forest.parent[i] < 0)
      result.log_partition += LogSumExpNegative(&belief[i * labels], labels);
  }
  // Downward pass: after it belief[i] holds U_i plus the messages of all neighbours.
  std::vector<double> cavity(labels);
  std::vector<double> down(labels);
  for (const int i : forest.order) {
    const int p = forest.parent[i];
    if (p < 0) continue;
    const std::size_t pi = static_cast<std::size_t>(p) * labels;
    const std::size_t ii = static_cast<std::size_t>(i) * labels;
    for (int l = 0; l < labels; ++l) cavity[l] = belief[pi + l] - up[ii + l];
    PottsMessage(cavity.data(), labels, forest.parent_weight[i], true, down.data());
    for (int l = 0; l < labels; ++l) belief[ii + l] += down[l];
  }
  result.marginals.resize(belief.size());
  for (int i = 0; i < energy.num_nodes(); ++i) {
    const double* b = &belief[static_cast<std::size_t>(i) * labels];
    const double log_z = LogSumExpNegative(b, labels);
    for (int l = 0; l < labels; ++l) {
      result.marginals[static_cast<std::size_t>(i) * labels + l] =
          static_cast<float>(std::exp(-b[l] - log_z));
    }
  }
  return result;
}

TreeBpResult TreeMap(const Energy& energy) {
  const Forest forest = BuildForest(energy);
  const int labels = energy.num_labels();
  std::vector<double> belief;
  std::vector<double> up;
  UpwardPass(energy, forest, false, belief, up);
  TreeBpResult result;
  result.labels.assign(energy.num_nodes(), 0);
  for (const int i : forest.order) {
    // belief[i] minus the message i sent up is the cost of i's subtree per label of i.
    const double* b = &belief[static_cast<std::size_t>(i) * labels];
    const int p = forest.parent[i];
    Label best = 0;
    double best_cost = 0.0;
    for (Label l = 0; l < labels; ++l) {
      const double cost = b[l] + (p >= 0 && l != result.labels[p] ? forest.parent_weight[i] : 0.0F);
      if (l == 0 || cost < best_cost) {
        best = l;
        best_cost = cost;
      }
    }
    result.labels[i] = best;
  }
  return result;
}

}  // namespace semap::crf
