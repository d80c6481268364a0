#include "crf/alpha_expansion.h"

#include <maxflow/graph.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/error.h"

namespace semap::crf {

namespace {

using Graph = maxflow::Graph<float, float, float>;

// Move variable t_i: 0 keeps the current label (source side), 1 takes alpha (sink side).
// add_tweights(n, cost_if_t1, cost_if_t0); add_edge(a, b, cost_if_ta0_tb1, cost_if_ta1_tb0).

enum class NodeState : std::uint8_t { kVariable, kKeeps, kAtAlpha };

struct ExpansionMove {
  const Energy& energy;
  // Incident edges of node i: edge_neighbour/edge_weight[edge_begin[i] .. edge_begin[i + 1]).
  std::vector<std::uint32_t> edge_begin;
  std::vector<std::uint32_t> edge_neighbour;
  std::vector<float> edge_weight;
  // Cliques of node i: member_clique[member_begin[i] .. member_begin[i + 1]).
  std::vector<std::uint32_t> member_begin;
  std::vector<std::uint32_t> member_clique;
  /// Upper bound of the energy a node can save by taking alpha over all its pairwise and
  /// higher-order terms, whatever the other nodes do.
  std::vector<float> max_gain;
  std::vector<float> gain_left;  // max_gain minus the edges to neighbours known to keep
  std::vector<NodeState> state;
  std::vector<int> graph_node;
  std::vector<float> cost_keep;  // unary-like cost of t = 0 per graph node
  std::vector<float> cost_take;  // ... of t = 1
  std::vector<std::uint32_t> fixed_queue;
  std::vector<char> clique_touched;
  std::vector<std::uint32_t> touched_cliques;
  std::vector<double> weight_at_label;
  std::vector<std::pair<int, float>> hub_members;  // (graph node, capacity) of one clique term
  std::unique_ptr<Graph> graph;
  int hub_degree;

  ExpansionMove(const Energy& e, int hub_degree_)
      : energy(e),
        max_gain(e.num_nodes(), 0.0F),
        state(e.num_nodes()),
        graph_node(e.num_nodes(), -1),
        clique_touched(e.cliques().size(), 0),
        weight_at_label(e.num_labels(), 0.0),
        hub_degree(hub_degree_) {
    const std::size_t n = e.num_nodes();
    edge_begin.assign(n + 1, 0);
    for (const PottsEdge& edge : e.edges()) {
      ++edge_begin[edge.i + 1];
      ++edge_begin[edge.j + 1];
    }
    std::partial_sum(edge_begin.begin(), edge_begin.end(), edge_begin.begin());
    edge_neighbour.resize(edge_begin[n]);
    edge_weight.resize(edge_begin[n]);
    std::vector<std::uint32_t> fill(edge_begin.begin(), edge_begin.end() - 1);
    for (const PottsEdge& edge : e.edges()) {
      edge_neighbour[fill[edge.i]] = edge.j;
      edge_weight[fill[edge.i]++] = edge.weight;
      edge_neighbour[fill[edge.j]] = edge.i;
      edge_weight[fill[edge.j]++] = edge.weight;
      max_gain[edge.i] += edge.weight;
      max_gain[edge.j] += edge.weight;
    }

    member_begin.assign(n + 1, 0);
    const auto cliques = e.cliques();
    for (const RobustPnClique& c : cliques) {
      for (const std::uint32_t i : e.clique_nodes(c)) ++member_begin[i + 1];
    }
    std::partial_sum(member_begin.begin(), member_begin.end(), member_begin.begin());
    member_clique.resize(member_begin[n]);
    fill.assign(member_begin.begin(), member_begin.end() - 1);
    for (std::size_t k = 0; k < cliques.size(); ++k) {
      const float slope = cliques[k].gamma_max / cliques[k].truncation;
      const auto nodes = e.clique_nodes(cliques[k]);
      const auto weights = e.clique_weights(cliques[k]);
      for (std::size_t m = 0; m < nodes.size(); ++m) {
        member_clique[fill[nodes[m]]++] = static_cast<std::uint32_t>(k);
        max_gain[nodes[m]] += slope * weights[m];
      }
    }
    const std::size_t max_nodes =
        n + 2 * cliques.size() + member_clique.size() / std::max(hub_degree, 1);
    const std::size_t max_edges = e.edges().size() + 2 * member_clique.size();
    graph = std::make_unique<Graph>(static_cast<int>(std::max<std::size_t>(max_nodes, 1)),
                                    static_cast<int>(std::max<std::size_t>(max_edges, 1)));
  }

  int AddGraphNode() {
    cost_keep.push_back(0.0F);
    cost_take.push_back(0.0F);
    return graph->add_node();
  }

  // Marks as keeping every node whose unary increase for alpha exceeds what it could still
  // gain; each fixed node lowers its neighbours' possible gain, so fixing cascades.
  void FixDominatedNodes(Label alpha, const std::vector<Label>& labels) {
    const int n = energy.num_nodes();
    fixed_queue.clear();
    for (int i = 0; i < n; ++i) {
      if (state[i] != NodeState::kVariable) continue;
      gain_left[i] = max_gain[i];
      const auto u = energy.unary(i);
      if (u[alpha] - u[labels[i]] > gain_left[i]) {
        state[i] = NodeState::kKeeps;
        fixed_queue.push_back(i);
      }
    }
    for (std::size_t head = 0; head < fixed_queue.size(); ++head) {
      const std::uint32_t f = fixed_queue[head];
      for (std::uint32_t k = edge_begin[f]; k < edge_begin[f + 1]; ++k) {
        const std::uint32_t j = edge_neighbour[k];
        if (state[j] != NodeState::kVariable) continue;
        gain_left[j] -= edge_weight[k];
        const auto u = energy.unary(j);
        if (u[alpha] - u[labels[j]] > gain_left[j]) {
          state[j] = NodeState::kKeeps;
          fixed_queue.push_back(j);
        }
      }
    }
  }

  /// Builds and solves the move to `alpha`; writes alpha into `labels` where the cut says so.
  /// Returns the number of graph nodes, or 0 when no node can switch.
  int Solve(Label alpha, std::vector<Label>& labels, bool prune) {
    const int n = energy.num_nodes();
    for (int i = 0; i < n; ++i) {
      state[i] = labels[i] == alpha ? NodeState::kAtAlpha : NodeState::kVariable;
    }
    if (prune) {
      gain_left.resize(n);
      FixDominatedNodes(alpha, labels);
    }
    graph->reset();
    cost_keep.clear();
    cost_take.clear();
    for (int i = 0; i < n; ++i) {
      graph_node[i] = -1;
      if (state[i] != NodeState::kVariable) continue;
      graph_node[i] = AddGraphNode();
      const auto u = energy.unary(i);
      cost_keep.back() = u[labels[i]];
      cost_take.back() = u[alpha];
    }
    if (cost_keep.empty()) return 0;

    touched_cliques.clear();
    for (int i = 0; i < n; ++i) {
      const int gi = graph_node[i];
      if (gi < 0) continue;
      for (std::uint32_t k = edge_begin[i]; k < edge_begin[i + 1]; ++k) {
        const std::uint32_t j = edge_neighbour[k];
        const float w = edge_weight[k];
        switch (state[j]) {
          case NodeState::kVariable:
            if (j < static_cast<std::uint32_t>(i)) break;  // each edge once
            if (labels[i] == labels[j]) {
              graph->add_edge(gi, graph_node[j], w, w);
            } else {
              // E(0,0) = E(0,1) = E(1,0) = w, E(1,1) = 0  ==  w [t_j = 0] + w [t_i = 0, t_j = 1].
              cost_keep[graph_node[j]] += w;
              graph->add_edge(gi, graph_node[j], w, 0.0F);
            }
            break;
          case NodeState::kAtAlpha:  // costs w unless i takes alpha too
            cost_keep[gi] += w;
            break;
          case NodeState::kKeeps:  // costs w if i takes alpha, or if i keeps another label
            if (labels[i] != labels[j]) cost_keep[gi] += w;
            cost_take[gi] += w;
            break;
        }
      }
      for (std::uint32_t k = member_begin[i]; k < member_begin[i + 1]; ++k) {
        const std::uint32_t c = member_clique[k];
        if (!clique_touched[c]) {
          clique_touched[c] = 1;
          touched_cliques.push_back(c);
        }
      }
    }
    for (const std::uint32_t c : touched_cliques) {
      AddClique(energy.cliques()[c], alpha, labels);
      clique_touched[c] = 0;
    }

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
      hub_members.clear();
      for (std::size_t k = 0; k < nodes.size(); ++k) {
        const int g = graph_node[nodes[k]];
        if (g >= 0) hub_members.push_back({g, static_cast<float>(slope * weights[k])});
      }
      // z = 1 selects A (w_i when i keeps), z = 0 pays c - a0.
      AddHub(static_cast<float>(c.gamma_max - a0), false, c.gamma_max);
    }

    // min(c, B) for the dominant label d != alpha, if there is one (N_d < Q).
    const Label d = static_cast<Label>(
        std::max_element(weight_at_label.begin(), weight_at_label.end()) - weight_at_label.begin());
    const double not_d = c.total_weight - weight_at_label[d];
    if (d == alpha || not_d >= c.truncation) return;
    const double b0 = slope * not_d;
    hub_members.clear();
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      const int g = graph_node[nodes[k]];
      if (g >= 0 && labels[nodes[k]] == d) {
        hub_members.push_back({g, static_cast<float>(slope * weights[k])});
      }
    }
    // y = 0 selects B (w_i when i of d takes alpha), y = 1 pays c - b0.
    if (!hub_members.empty()) AddHub(static_cast<float>(c.gamma_max - b0), true, c.gamma_max);
  }

  // One auxiliary variable s over hub_members, as copies of at most hub_degree members each,
  // linked to the first copy (a star: augmenting paths through the term stay short) by links of
  // capacity 2 gamma_max, which no minimum cut breaks (keeping every copy
  // at the terminal-paying side costs at most gamma_max), and with the terminal cost split
  // between copies by their members' capacity. The energy is that of one node, but flow leaves
  // through the nearest copy: a single hub of thousands of arcs, orphaned again and again,
  // makes Boykov-Kolmogorov rescan all of them and dominated the run time.
  //   is_y = false: s = 0 pays `cost`; members (g, w) pay w when g = 0 and s = 1.
  //   is_y = true:  s = 1 pays `cost`; members (g, w) pay w when g = 1 and s = 0.
  void AddHub(float cost, bool is_y, float gamma_max) {
    const std::size_t degree = hub_degree > 0 ? hub_degree : hub_members.size();
    double total = 0.0;
    for (const auto& m : hub_members) total += m.second;
    const std::size_t copies = (hub_members.size() + degree - 1) / degree;
    int root = -1;
    for (std::size_t k = 0; k < copies; ++k) {
      const int s = AddGraphNode();
      const std::size_t end = std::min(hub_members.size(), (k + 1) * degree);
      double group = 0.0;
      for (std::size_t m = k * degree; m < end; ++m) {
        const auto [g, w] = hub_members[m];
        group += w;
        if (is_y) {
          graph->add_edge(s, g, w, 0.0F);
        } else {
          graph->add_edge(g, s, w, 0.0F);
        }
      }
      const float share =
          static_cast<float>(total > 0 ? cost * group / total : cost / static_cast<double>(copies));
      (is_y ? cost_take : cost_keep)[s] += share;
      if (root >= 0) {
        graph->add_edge(root, s, 2.0F * gamma_max, 2.0F * gamma_max);
      } else {
        root = s;
      }
    }
  }
};

}  // namespace

void ExpansionOptions::Check() const {
  if (max_sweeps < 1) throw Error("alpha-expansion options: at least one sweep is needed");
  if (hub_degree < 0) throw Error("alpha-expansion options: hub degree must be >= 0");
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
    ExpansionMove move(energy, options.hub_degree);
    std::vector<Label> proposal;
    const int num_labels = energy.num_labels();
    progress.BeginStage("alpha-expansion", static_cast<int64_t>(options.max_sweeps) * num_labels);
    // A move to alpha from a labelling it was already solved for cannot improve it (its result
    // was kept, or rejected as no better), so it is skipped until another move changes labels.
    long long version = 0;
    std::vector<long long> solved_at(num_labels, -1);
    for (int sweep = 0; sweep < options.max_sweeps; ++sweep) {
      bool changed = false;
      for (Label alpha = 0; alpha < num_labels; ++alpha) {
        if (solved_at[alpha] == version) {
          summary.energy_after_move.push_back(current);
          summary.move_seconds.push_back(0.0);
          progress.Advance();
          continue;
        }
        // With two labels the move to 1 from all-zero is the whole binary problem, solved
        // exactly by one cut (submodular: Potts and Robust P^N).
        const bool exact_binary = num_labels == 2 && sweep == 0 && alpha == 1;
        const auto move_start = std::chrono::steady_clock::now();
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
            ++version;
          }
        }
        solved_at[alpha] = version;
        summary.energy_after_move.push_back(current);
        summary.move_seconds.push_back(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - move_start).count());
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
