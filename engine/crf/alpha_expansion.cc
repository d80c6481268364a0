#include "crf/alpha_expansion.h"

#include <maxflow/graph.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "core/error.h"

namespace semap::crf {

namespace {

using Graph = maxflow::Graph<float, float, float>;

// Move variable t_i: 0 keeps the current label (source side), 1 takes alpha (sink side).
// add_tweights(n, cost_if_t1, cost_if_t0); add_edge(a, b, cost_if_ta0_tb1, cost_if_ta1_tb0).

enum class NodeState : std::uint8_t { kVariable, kKeeps, kAtAlpha };

struct ExpansionMove {
  const Energy& energy;
  /// Upper bound of the energy a node can save by taking alpha, over all its pairwise and
  /// higher-order terms, whatever the other nodes do.
  std::vector<float> max_gain;
  std::vector<NodeState> state;
  std::vector<int> graph_node;
  std::vector<float> cost_keep;  // unary-like cost of t = 0 per graph node
  std::vector<float> cost_take;  // ... of t = 1
  std::vector<double> weight_at_label;
  std::unique_ptr<Graph> graph;

  explicit ExpansionMove(const Energy& e)
      : energy(e),
        max_gain(e.num_nodes(), 0.0F),
        state(e.num_nodes()),
        graph_node(e.num_nodes(), -1),
        weight_at_label(e.num_labels(), 0.0) {
    for (const PottsEdge& edge : e.edges()) {
      max_gain[edge.i] += edge.weight;
      max_gain[edge.j] += edge.weight;
    }
    std::size_t clique_node_count = 0;
    for (const RobustPnClique& c : e.cliques()) {
      const float slope = c.gamma_max / c.truncation;
      const auto nodes = e.clique_nodes(c);
      const auto weights = e.clique_weights(c);
      for (std::size_t k = 0; k < nodes.size(); ++k) max_gain[nodes[k]] += slope * weights[k];
      clique_node_count += nodes.size();
    }
    const std::size_t max_nodes = e.num_nodes() + 2 * e.cliques().size();
    const std::size_t max_edges = e.edges().size() + clique_node_count;
    graph = std::make_unique<Graph>(static_cast<int>(std::max<std::size_t>(max_nodes, 1)),
                                    static_cast<int>(std::max<std::size_t>(max_edges, 1)));
  }

  int AddGraphNode() {
    cost_keep.push_back(0.0F);
    cost_take.push_back(0.0F);
    return graph->add_node();
  }

  /// Builds and solves the move to `alpha`; writes alpha into `labels` where the cut says so.
  /// Returns the number of graph nodes, or 0 when no node can switch.
  int Solve(Label alpha, std::vector<Label>& labels, bool prune) {
    const int n = energy.num_nodes();
    graph->reset();
    cost_keep.clear();
    cost_take.clear();
    int variables = 0;
    for (int i = 0; i < n; ++i) {
      graph_node[i] = -1;
      const Label x = labels[i];
      if (x == alpha) {
        state[i] = NodeState::kAtAlpha;
        continue;
      }
      const auto u = energy.unary(i);
      if (prune && u[alpha] - u[x] > max_gain[i]) {
        state[i] = NodeState::kKeeps;
        continue;
      }
      state[i] = NodeState::kVariable;
      graph_node[i] = AddGraphNode();
      cost_keep.back() = u[x];
      cost_take.back() = u[alpha];
      ++variables;
    }
    if (variables == 0) return 0;

    for (const PottsEdge& e : energy.edges()) {
      const NodeState si = state[e.i];
      const NodeState sj = state[e.j];
      if (si != NodeState::kVariable && sj != NodeState::kVariable) continue;
      if (si == NodeState::kVariable && sj == NodeState::kVariable) {
        const int gi = graph_node[e.i];
        const int gj = graph_node[e.j];
        if (labels[e.i] == labels[e.j]) {
          graph->add_edge(gi, gj, e.weight, e.weight);
        } else {
          // E(0,0) = E(0,1) = E(1,0) = w, E(1,1) = 0  ==  w [t_j = 0] + w [t_i = 0, t_j = 1].
          cost_keep[gj] += e.weight;
          graph->add_edge(gi, gj, e.weight, 0.0F);
        }
        continue;
      }
      // One variable v, the other fixed: at alpha (cost w unless v takes alpha) or keeping a
      // label other than alpha (cost w if v takes alpha, or if v keeps a different label).
      const bool i_variable = si == NodeState::kVariable;
      const std::uint32_t v = i_variable ? e.i : e.j;
      const std::uint32_t f = i_variable ? e.j : e.i;
      const int gv = graph_node[v];
      if (state[f] == NodeState::kAtAlpha) {
        cost_keep[gv] += e.weight;
      } else {
        if (labels[v] != labels[f]) cost_keep[gv] += e.weight;
        cost_take[gv] += e.weight;
      }
    }

    for (const RobustPnClique& c : energy.cliques()) AddClique(c, alpha, labels);

    for (std::size_t g = 0; g < cost_keep.size(); ++g) {
      const float base = std::min(cost_keep[g], cost_take[g]);
      graph->add_tweights(static_cast<int>(g), cost_take[g] - base, cost_keep[g] - base);
    }
    graph->maxflow();
    for (int i = 0; i < n; ++i) {
      if (graph_node[i] >= 0 && graph->what_segment(graph_node[i]) == Graph::SINK) {
        labels[i] = alpha;
      }
    }
    return static_cast<int>(cost_keep.size());
  }

  // psi = min(c, A(t), B(t)) with A the cost of alpha (falls as nodes take alpha) and B the
  // cost of the current dominant label d (rises as d's nodes take alpha). Since Q <= W / 2, A
  // and B are never both below c, so psi = min(c, A) + min(c, B) - c, and each min is one
  // auxiliary node (Kohli, Ladicky, Torr 2009).
  void AddClique(const RobustPnClique& c, Label alpha, const std::vector<Label>& labels) {
    const auto nodes = energy.clique_nodes(c);
    const auto weights = energy.clique_weights(c);
    bool any_variable = false;
    std::fill(weight_at_label.begin(), weight_at_label.end(), 0.0);
    double fixed_not_alpha = 0.0;  // weight of nodes that keep a label other than alpha
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      const std::uint32_t i = nodes[k];
      weight_at_label[labels[i]] += weights[k];
      if (state[i] == NodeState::kVariable) any_variable = true;
      if (state[i] == NodeState::kKeeps) fixed_not_alpha += weights[k];
    }
    if (!any_variable) return;
    const double slope = c.gamma_max / c.truncation;

    // min(c, A): A = slope * (fixed_not_alpha + sum_variable w_i [t_i = 0]).
    const double a0 = slope * fixed_not_alpha;
    if (a0 < c.gamma_max) {
      const int z = AddGraphNode();  // z = 1 selects A, z = 0 pays c
      cost_keep[z] += static_cast<float>(c.gamma_max - a0);
      for (std::size_t k = 0; k < nodes.size(); ++k) {
        const int g = graph_node[nodes[k]];
        if (g >= 0) graph->add_edge(g, z, static_cast<float>(slope * weights[k]), 0.0F);
      }
    }

    // min(c, B) for the dominant label d != alpha, if there is one (N_d < Q).
    const Label d = static_cast<Label>(
        std::max_element(weight_at_label.begin(), weight_at_label.end()) - weight_at_label.begin());
    const double not_d = c.total_weight - weight_at_label[d];
    if (d == alpha || not_d >= c.truncation) return;
    const double b0 = slope * not_d;
    const int y = AddGraphNode();  // y = 0 selects B, y = 1 pays c
    cost_take[y] += static_cast<float>(c.gamma_max - b0);
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      const int g = graph_node[nodes[k]];
      if (g >= 0 && labels[nodes[k]] == d) {
        graph->add_edge(y, g, static_cast<float>(slope * weights[k]), 0.0F);
      }
    }
  }
};

}  // namespace

void ExpansionOptions::Check() const {
  if (max_sweeps < 1) throw Error("alpha-expansion options: at least one sweep is needed");
}

std::string ExpansionSummary::BriefReport() const {
  char line[256];
  std::snprintf(line, sizeof(line),
                "alpha-expansion: energy %.6g -> %.6g, %d sweeps, %d of %zu moves kept, "
                "%lld graph nodes, %.3f s",
                initial_energy, final_energy, sweeps, moves_accepted, energy_after_move.size(),
                graph_nodes, seconds);
  return line;
}

ExpansionSummary AlphaExpansion(const Energy& energy, std::vector<Label>& labels,
                                const ExpansionOptions& options, Progress& progress) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  if (labels.empty()) labels = energy.UnaryArgmin();
  if (labels.size() != static_cast<std::size_t>(energy.num_nodes())) {
    throw std::invalid_argument("alpha-expansion: " + std::to_string(labels.size()) +
                                " labels for " + std::to_string(energy.num_nodes()) + " nodes");
  }

  ExpansionSummary summary;
  double current = energy.Evaluate(labels);
  summary.initial_energy = current;
  if (energy.num_nodes() > 0 && energy.num_labels() > 1) {
    ExpansionMove move(energy);
    std::vector<Label> proposal;
    const int num_labels = energy.num_labels();
    progress.BeginStage("alpha-expansion", static_cast<int64_t>(options.max_sweeps) * num_labels);
    for (int sweep = 0; sweep < options.max_sweeps; ++sweep) {
      bool changed = false;
      for (Label alpha = 0; alpha < num_labels; ++alpha) {
        // With two labels the move to 1 from all-zero is the whole binary problem, solved
        // exactly by one cut (submodular: Potts and Robust P^N).
        const bool exact_binary = num_labels == 2 && sweep == 0 && alpha == 1;
        proposal = exact_binary ? std::vector<Label>(labels.size(), 0) : labels;
        const int nodes = move.Solve(alpha, proposal, options.prune_dominated_nodes);
        summary.graph_nodes += nodes;
        if ((nodes > 0 || exact_binary) && proposal != labels) {
          const double proposed = energy.Evaluate(proposal);
          // The cut is exact, so a worse proposal can only come from float rounding.
          if (proposed < current) {
            labels.swap(proposal);
            current = proposed;
            changed = true;
            ++summary.moves_accepted;
          }
        }
        summary.energy_after_move.push_back(current);
        progress.Advance();
      }
      ++summary.sweeps;
      if (!changed) break;
    }
    progress.EndStage();
  }
  summary.final_energy = current;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace semap::crf
