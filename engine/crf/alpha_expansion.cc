#include "crf/alpha_expansion.h"

#include <maxflow/graph.h>

#include <algorithm>
#include <chrono>
#include <cmath>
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

// kOut: not a variable of the current move (keeps its label, or is at alpha already);
// kVariable: may switch; kFixed: a candidate that dominance pruning made keep its label.
enum class NodeState : std::uint8_t { kOut, kVariable, kFixed };

struct MoveResult {
  int graph_nodes = 0;
  bool accepted = false;
  double delta = 0.0;  ///< energy change of the accepted move
};

// The static structure of an energy (adjacency, clique memberships, candidate labels) and,
// for the current labelling, the weight of every clique's members at every label, so that a
// move touches only its variables, their edges and their cliques.
class ExpansionSolver {
 public:
  ExpansionSolver(const Energy& e, const ExpansionOptions& options)
      : energy_(e),
        num_labels_(e.num_labels()),
        hub_degree_(options.hub_degree),
        prune_(options.prune_dominated_nodes),
        max_distance_(e.MaxDistance()),
        max_gain_(e.num_nodes(), 0.0F),
        gain_left_(e.num_nodes(), 0.0F),
        state_(e.num_nodes(), NodeState::kOut),
        graph_node_(e.num_nodes(), -1),
        moving_(e.num_nodes(), 0),
        clique_stamp_(e.cliques().size(), 0),
        clique_slot_(e.cliques().size(), 0),
        weight_at_(e.cliques().size() * e.num_labels(), 0.0) {
    const std::size_t n = e.num_nodes();
    edge_begin_.assign(n + 1, 0);
    for (const PottsEdge& edge : e.edges()) {
      ++edge_begin_[edge.i + 1];
      ++edge_begin_[edge.j + 1];
    }
    std::partial_sum(edge_begin_.begin(), edge_begin_.end(), edge_begin_.begin());
    edge_neighbour_.resize(edge_begin_[n]);
    edge_weight_.resize(edge_begin_[n]);
    std::vector<std::uint32_t> fill(edge_begin_.begin(), edge_begin_.end() - 1);
    for (const PottsEdge& edge : e.edges()) {
      edge_neighbour_[fill[edge.i]] = edge.j;
      edge_weight_[fill[edge.i]++] = edge.weight;
      edge_neighbour_[fill[edge.j]] = edge.i;
      edge_weight_[fill[edge.j]++] = edge.weight;
      max_gain_[edge.i] += max_distance_ * edge.weight;
      max_gain_[edge.j] += max_distance_ * edge.weight;
    }

    member_begin_.assign(n + 1, 0);
    const auto cliques = e.cliques();
    for (const RobustPnClique& c : cliques) {
      for (const std::uint32_t i : e.clique_nodes(c)) ++member_begin_[i + 1];
    }
    std::partial_sum(member_begin_.begin(), member_begin_.end(), member_begin_.begin());
    member_clique_.resize(member_begin_[n]);
    member_weight_.resize(member_begin_[n]);
    fill.assign(member_begin_.begin(), member_begin_.end() - 1);
    for (std::size_t k = 0; k < cliques.size(); ++k) {
      const float slope = cliques[k].gamma_max / cliques[k].truncation;
      const auto nodes = e.clique_nodes(cliques[k]);
      const auto weights = e.clique_weights(cliques[k]);
      for (std::size_t m = 0; m < nodes.size(); ++m) {
        member_weight_[fill[nodes[m]]] = weights[m];
        member_clique_[fill[nodes[m]]++] = static_cast<std::uint32_t>(k);
        max_gain_[nodes[m]] += slope * weights[m];
      }
    }

    if (std::isfinite(options.candidate_margin)) {
      // Candidate lists per label, node-sorted (a counting sort by label).
      candidate_begin_.assign(num_labels_ + 1, 0);
      std::vector<float> best(n);
      for (std::size_t i = 0; i < n; ++i) {
        const auto u = e.unary(static_cast<int>(i));
        best[i] = *std::min_element(u.begin(), u.end());
        for (int l = 0; l < num_labels_; ++l) {
          if (u[l] - best[i] <= options.candidate_margin) ++candidate_begin_[l + 1];
        }
      }
      std::partial_sum(candidate_begin_.begin(), candidate_begin_.end(), candidate_begin_.begin());
      candidates_.resize(candidate_begin_.back());
      fill.assign(candidate_begin_.begin(), candidate_begin_.end() - 1);
      for (std::size_t i = 0; i < n; ++i) {
        const auto u = e.unary(static_cast<int>(i));
        for (int l = 0; l < num_labels_; ++l) {
          if (u[l] - best[i] <= options.candidate_margin) {
            candidates_[fill[l]++] = static_cast<std::uint32_t>(i);
          }
        }
      }
    }
    // The graph grows as needed; start at the size of a move over every node.
    graph_ = std::make_unique<Graph>(static_cast<int>(std::max<std::size_t>(n, 1)),
                                     static_cast<int>(std::max<std::size_t>(e.edges().size(), 1)));
  }

  /// Sets the labelling that moves start from (recomputes the clique tables).
  void SetLabels(const std::vector<Label>& labels) {
    std::fill(weight_at_.begin(), weight_at_.end(), 0.0);
    const auto cliques = energy_.cliques();
    for (std::size_t c = 0; c < cliques.size(); ++c) {
      const auto nodes = energy_.clique_nodes(cliques[c]);
      const auto weights = energy_.clique_weights(cliques[c]);
      double* at = &weight_at_[c * num_labels_];
      for (std::size_t k = 0; k < nodes.size(); ++k) at[labels[nodes[k]]] += weights[k];
    }
  }

  /// Builds and solves the move to `alpha` from `labels` (the labelling last set or moved to)
  /// and applies it when it lowers the energy.
  MoveResult Move(Label alpha, std::vector<Label>& labels) {
    ++stamp_;
    vars_.clear();
    auto consider = [&](std::uint32_t i) {
      if (labels[i] == alpha) return;
      state_[i] = NodeState::kVariable;
      vars_.push_back(i);
    };
    if (candidate_begin_.empty()) {
      for (int i = 0; i < energy_.num_nodes(); ++i) consider(static_cast<std::uint32_t>(i));
    } else {
      for (std::uint32_t k = candidate_begin_[alpha]; k < candidate_begin_[alpha + 1]; ++k) {
        consider(candidates_[k]);
      }
      // Where the other terms can outweigh any unary gap: neighbours of alpha's nodes, and the
      // members of cliques whose dominant label is alpha.
      for (int i = 0; i < energy_.num_nodes(); ++i) {
        if (labels[i] != alpha) continue;
        for (std::uint32_t k = edge_begin_[i]; k < edge_begin_[i + 1]; ++k) {
          const std::uint32_t j = edge_neighbour_[k];
          if (state_[j] == NodeState::kOut) consider(j);
        }
      }
      const auto cliques = energy_.cliques();
      for (std::size_t c = 0; c < cliques.size(); ++c) {
        const double* at = &weight_at_[c * num_labels_];
        if (std::max_element(at, at + num_labels_) - at != alpha) continue;
        for (const std::uint32_t j : energy_.clique_nodes(cliques[c])) {
          if (state_[j] == NodeState::kOut) consider(j);
        }
      }
    }
    if (prune_) FixDominatedNodes(alpha, labels);

    graph_->reset();
    cost_keep_.clear();
    cost_take_.clear();
    std::size_t kept = 0;
    for (const std::uint32_t i : vars_) {
      if (state_[i] != NodeState::kVariable) {
        state_[i] = NodeState::kOut;
        continue;
      }
      vars_[kept++] = i;
      graph_node_[i] = AddGraphNode();
      const auto u = energy_.unary(static_cast<int>(i));
      cost_keep_.back() = u[labels[i]];
      cost_take_.back() = u[alpha];
    }
    vars_.resize(kept);
    if (vars_.empty()) return {};

    for (const std::uint32_t i : vars_) AddEdgesOf(i, alpha, labels);
    AddCliques(alpha, labels);
    for (std::size_t g = 0; g < cost_keep_.size(); ++g) {
      const float base = std::min(cost_keep_[g], cost_take_[g]);
      graph_->add_tweights(static_cast<int>(g), cost_take_[g] - base, cost_keep_[g] - base);
    }
    graph_->maxflow();

    moved_.clear();
    for (const std::uint32_t i : vars_) {
      if (graph_->what_segment(graph_node_[i]) == Graph::SINK) moved_.push_back(i);
      state_[i] = NodeState::kOut;
    }
    MoveResult result;
    result.graph_nodes = static_cast<int>(cost_keep_.size());
    if (moved_.empty()) return result;
    result.delta = ApplyIfLower(alpha, labels);
    result.accepted = result.delta < 0.0;
    if (!result.accepted) result.delta = 0.0;
    return result;
  }

 private:
  int AddGraphNode() {
    cost_keep_.push_back(0.0F);
    cost_take_.push_back(0.0F);
    return graph_->add_node();
  }

  // Marks as fixed every variable whose unary increase for alpha exceeds what it could still
  // gain (exact: it keeps its label in every optimal move). An edge of weight w to a node j that
  // keeps its label gains i exactly w (d(l_i, l_j) - d(alpha, l_j)) instead of the w d_max that
  // max_gain_ allows (with Potts: nothing when the labels differ, -w when they agree), so each
  // fixed node lowers its neighbours' possible gain and fixing cascades.
  void FixDominatedNodes(Label alpha, const std::vector<Label>& labels) {
    fixed_queue_.clear();
    auto dominated = [&](std::uint32_t i) {
      const auto u = energy_.unary(static_cast<int>(i));
      return u[alpha] - u[labels[i]] > gain_left_[i];
    };
    auto kept_edge = [&](std::uint32_t i, std::uint32_t j, float w) {
      const Label lj = labels[j];
      return w * (max_distance_ - energy_.Distance(labels[i], lj) + energy_.Distance(alpha, lj));
    };
    for (const std::uint32_t i : vars_) {
      float gain = max_gain_[i];
      for (std::uint32_t k = edge_begin_[i]; k < edge_begin_[i + 1]; ++k) {
        const std::uint32_t j = edge_neighbour_[k];
        if (state_[j] == NodeState::kOut && labels[j] != alpha) {
          gain -= kept_edge(i, j, edge_weight_[k]);
        }
      }
      gain_left_[i] = gain;
    }
    for (const std::uint32_t i : vars_) {
      if (state_[i] == NodeState::kVariable && dominated(i)) {
        state_[i] = NodeState::kFixed;
        fixed_queue_.push_back(i);
      }
    }
    for (std::size_t head = 0; head < fixed_queue_.size(); ++head) {
      const std::uint32_t f = fixed_queue_[head];
      for (std::uint32_t k = edge_begin_[f]; k < edge_begin_[f + 1]; ++k) {
        const std::uint32_t j = edge_neighbour_[k];
        if (state_[j] != NodeState::kVariable) continue;
        gain_left_[j] -= kept_edge(j, f, edge_weight_[k]);
        if (dominated(j)) {
          state_[j] = NodeState::kFixed;
          fixed_queue_.push_back(j);
        }
      }
    }
  }

  void AddEdgesOf(std::uint32_t i, Label alpha, const std::vector<Label>& labels) {
    const int gi = graph_node_[i];
    const Label li = labels[i];
    for (std::uint32_t k = edge_begin_[i]; k < edge_begin_[i + 1]; ++k) {
      const std::uint32_t j = edge_neighbour_[k];
      const float w = edge_weight_[k];
      const Label lj = labels[j];
      if (state_[j] == NodeState::kVariable) {
        if (j < i) continue;  // each edge once
        if (li == lj) {
          // E(0,0) = E(1,1) = 0, E(0,1) = E(1,0) = w d(l, alpha).
          const float b = w * energy_.Distance(li, alpha);
          graph_->add_edge(gi, graph_node_[j], b, b);
        } else {
          // E(0,0) = a = w d(l_i, l_j), E(0,1) = b = w d(l_i, alpha), E(1,0) = c = w d(alpha, l_j),
          // E(1,1) = 0  ==  c [t_j = 0] + (a - c) [t_i = 0] + (b + c - a) [t_i = 0, t_j = 1],
          // with b + c - a >= 0 by the triangle inequality (Potts: a = b = c = w).
          const float a = w * energy_.Distance(li, lj);
          const float b = w * energy_.Distance(li, alpha);
          const float c = w * energy_.Distance(alpha, lj);
          cost_keep_[graph_node_[j]] += c;
          cost_keep_[gi] += a - c;
          graph_->add_edge(gi, graph_node_[j], std::max(0.0F, b + c - a), 0.0F);
        }
      } else if (lj == alpha) {  // costs w d(l_i, alpha) unless i takes alpha too
        cost_keep_[gi] += w * energy_.Distance(li, alpha);
      } else {  // j keeps its label
        cost_keep_[gi] += w * energy_.Distance(li, lj);
        cost_take_[gi] += w * energy_.Distance(alpha, lj);
      }
    }
  }

  // Groups the variables by clique (cliques without variables cost nothing to the cut) and
  // adds each clique's terms.
  void AddCliques(Label alpha, const std::vector<Label>& labels) {
    touched_.clear();
    slot_begin_.clear();
    for (const std::uint32_t i : vars_) {
      for (std::uint32_t k = member_begin_[i]; k < member_begin_[i + 1]; ++k) {
        const std::uint32_t c = member_clique_[k];
        if (clique_stamp_[c] != stamp_) {
          clique_stamp_[c] = stamp_;
          clique_slot_[c] = static_cast<std::uint32_t>(touched_.size());
          touched_.push_back(c);
          slot_begin_.push_back(0);
        }
        ++slot_begin_[clique_slot_[c]];
      }
    }
    if (touched_.empty()) return;
    slot_begin_.push_back(0);
    std::exclusive_scan(slot_begin_.begin(), slot_begin_.end(), slot_begin_.begin(), 0U);
    slot_members_.resize(slot_begin_.back());
    slot_fill_.assign(slot_begin_.begin(), slot_begin_.end() - 1);
    for (const std::uint32_t i : vars_) {
      for (std::uint32_t k = member_begin_[i]; k < member_begin_[i + 1]; ++k) {
        slot_members_[slot_fill_[clique_slot_[member_clique_[k]]]++] = {i, member_weight_[k]};
      }
    }
    for (std::size_t s = 0; s < touched_.size(); ++s) {
      const std::span<const std::pair<std::uint32_t, float>> members(
          slot_members_.data() + slot_begin_[s], slot_members_.data() + slot_begin_[s + 1]);
      AddClique(touched_[s], members, alpha, labels);
    }
  }

  // psi = min(c, A(t), B(t)) with A the cost of alpha (falls as nodes take alpha) and B the
  // cost of the current dominant label d (rises as d's nodes take alpha). Since Q <= W / 2, A
  // and B are never both below c, so psi = min(c, A) + min(c, B) - c, and each min is one
  // auxiliary node (Kohli, Ladicky, Torr 2009), or a sum of unaries when the linear part can
  // never reach c in this move. `members` are the clique's variables with their weights.
  void AddClique(std::uint32_t index, std::span<const std::pair<std::uint32_t, float>> members,
                 Label alpha, const std::vector<Label>& labels) {
    const RobustPnClique& c = energy_.cliques()[index];
    const double* at = &weight_at_[static_cast<std::size_t>(index) * num_labels_];
    const double slope = c.gamma_max / c.truncation;
    double variable_weight = 0.0;
    for (const auto& m : members) variable_weight += m.second;
    // Weight of the nodes that keep a label other than alpha.
    const double fixed_not_alpha = std::max(0.0, c.total_weight - at[alpha] - variable_weight);

    // min(c, A): A = slope * (fixed_not_alpha + sum_variable w_i [t_i = 0]).
    const double a0 = slope * fixed_not_alpha;
    if (a0 < c.gamma_max) {
      hub_members_.clear();
      for (const auto& [i, w] : members) {
        hub_members_.push_back({graph_node_[i], static_cast<float>(slope * w)});
      }
      if (a0 + slope * variable_weight <= c.gamma_max) {
        for (const auto& [g, w] : hub_members_) cost_keep_[g] += w;
      } else {
        // z = 1 selects A (w_i when i keeps), z = 0 pays c - a0.
        AddHub(static_cast<float>(c.gamma_max - a0), false, c.gamma_max);
      }
    }

    // min(c, B) for the dominant label d != alpha, if there is one (N_d < Q).
    const Label d = static_cast<Label>(std::max_element(at, at + num_labels_) - at);
    const double not_d = c.total_weight - at[d];
    if (d == alpha || not_d >= c.truncation) return;
    const double b0 = slope * std::max(0.0, not_d);
    hub_members_.clear();
    double d_weight = 0.0;
    for (const auto& [i, w] : members) {
      if (labels[i] != d) continue;
      hub_members_.push_back({graph_node_[i], static_cast<float>(slope * w)});
      d_weight += w;
    }
    if (hub_members_.empty()) return;
    if (b0 + slope * d_weight <= c.gamma_max) {
      for (const auto& [g, w] : hub_members_) cost_take_[g] += w;
    } else {
      // y = 0 selects B (w_i when i of d takes alpha), y = 1 pays c - b0.
      AddHub(static_cast<float>(c.gamma_max - b0), true, c.gamma_max);
    }
  }

  // One auxiliary variable s over hub_members_, as copies of at most hub_degree members each,
  // linked to the first copy (a star: augmenting paths through the term stay short) by links of
  // capacity 2 gamma_max, which no minimum cut breaks (keeping every copy
  // at the terminal-paying side costs at most gamma_max), and with the terminal cost split
  // between copies by their members' capacity. The energy is that of one node, but flow leaves
  // through the nearest copy: a single hub of thousands of arcs, orphaned again and again,
  // makes Boykov-Kolmogorov rescan all of them and dominated the run time.
  //   is_y = false: s = 0 pays `cost`; members (g, w) pay w when g = 0 and s = 1.
  //   is_y = true:  s = 1 pays `cost`; members (g, w) pay w when g = 1 and s = 0.
  void AddHub(float cost, bool is_y, float gamma_max) {
    const std::size_t degree = hub_degree_ > 0 ? hub_degree_ : hub_members_.size();
    double total = 0.0;
    for (const auto& m : hub_members_) total += m.second;
    const std::size_t copies = (hub_members_.size() + degree - 1) / degree;
    int root = -1;
    for (std::size_t k = 0; k < copies; ++k) {
      const int s = AddGraphNode();
      const std::size_t end = std::min(hub_members_.size(), (k + 1) * degree);
      double group = 0.0;
      for (std::size_t m = k * degree; m < end; ++m) {
        const auto [g, w] = hub_members_[m];
        group += w;
        if (is_y) {
          graph_->add_edge(s, g, w, 0.0F);
        } else {
          graph_->add_edge(g, s, w, 0.0F);
        }
      }
      const float share =
          static_cast<float>(total > 0 ? cost * group / total : cost / static_cast<double>(copies));
      (is_y ? cost_take_ : cost_keep_)[s] += share;
      if (root >= 0) {
        graph_->add_edge(root, s, 2.0F * gamma_max, 2.0F * gamma_max);
      } else {
        root = s;
      }
    }
  }

  // As Energy::CliqueCost, from the table.
  double CliqueCost(std::uint32_t index) const {
    const RobustPnClique& c = energy_.cliques()[index];
    const double* at = &weight_at_[static_cast<std::size_t>(index) * num_labels_];
    const double disagreeing = c.total_weight - *std::max_element(at, at + num_labels_);
    return std::min<double>(c.gamma_max, c.gamma_max / c.truncation * disagreeing);
  }

  // The exact energy change of moving moved_ to alpha, in double precision over the moved
  // nodes' terms only; applied to `labels` and the clique tables when negative.
  double ApplyIfLower(Label alpha, std::vector<Label>& labels) {
    ++stamp_;
    for (const std::uint32_t i : moved_) moving_[i] = 1;
    double delta = 0.0;
    changed_.clear();
    saved_rows_.clear();
    for (const std::uint32_t i : moved_) {
      const Label from = labels[i];
      const auto u = energy_.unary(static_cast<int>(i));
      delta += static_cast<double>(u[alpha]) - u[from];
      for (std::uint32_t k = edge_begin_[i]; k < edge_begin_[i + 1]; ++k) {
        const std::uint32_t j = edge_neighbour_[k];
        const double w = edge_weight_[k];
        if (moving_[j]) {
          if (j < i) continue;  // both end at alpha; count the edge once
          delta -= w * energy_.Distance(from, labels[j]);
        } else {
          delta += w * (energy_.Distance(alpha, labels[j]) - energy_.Distance(from, labels[j]));
        }
      }
      for (std::uint32_t k = member_begin_[i]; k < member_begin_[i + 1]; ++k) {
        const std::uint32_t c = member_clique_[k];
        double* at = &weight_at_[static_cast<std::size_t>(c) * num_labels_];
        if (clique_stamp_[c] != stamp_) {
          clique_stamp_[c] = stamp_;
          changed_.push_back(c);
          saved_rows_.insert(saved_rows_.end(), at, at + num_labels_);
          delta -= CliqueCost(c);
        }
        at[from] -= member_weight_[k];
        at[alpha] += member_weight_[k];
      }
    }
    for (const std::uint32_t c : changed_) delta += CliqueCost(c);
    for (const std::uint32_t i : moved_) moving_[i] = 0;
    if (delta < 0.0) {
      for (const std::uint32_t i : moved_) labels[i] = alpha;
    } else {
      for (std::size_t k = 0; k < changed_.size(); ++k) {
        std::copy_n(saved_rows_.data() + k * num_labels_, num_labels_,
                    &weight_at_[static_cast<std::size_t>(changed_[k]) * num_labels_]);
      }
    }
    return delta;
  }

  const Energy& energy_;
  int num_labels_;
  int hub_degree_;
  bool prune_;
  float max_distance_;  // the largest d(a, b) of the energy
  // Incident edges of node i: edge_neighbour_/edge_weight_[edge_begin_[i] .. edge_begin_[i+1]).
  std::vector<std::uint32_t> edge_begin_;
  std::vector<std::uint32_t> edge_neighbour_;
  std::vector<float> edge_weight_;
  // Cliques of node i and its weight in them: member_*[member_begin_[i] .. member_begin_[i+1]).
  std::vector<std::uint32_t> member_begin_;
  std::vector<std::uint32_t> member_clique_;
  std::vector<float> member_weight_;
  // Nodes whose unary admits label l: candidates_[candidate_begin_[l] .. candidate_begin_[l+1]);
  // empty = every node (exact).
  std::vector<std::uint32_t> candidate_begin_;
  std::vector<std::uint32_t> candidates_;
  /// Upper bound of the energy a node can save by taking alpha over all its pairwise and
  /// higher-order terms, whatever the other nodes do.
  std::vector<float> max_gain_;
  std::vector<float> gain_left_;
  std::vector<NodeState> state_;
  std::vector<int> graph_node_;  // valid for the current move's variables
  std::vector<char> moving_;
  // Per clique: the move (stamp) that last touched it and its slot in touched_.
  std::uint32_t stamp_ = 0;
  std::vector<std::uint32_t> clique_stamp_;
  std::vector<std::uint32_t> clique_slot_;
  std::vector<double> weight_at_;  // clique-major: weight of the clique's members per label

  std::vector<std::uint32_t> vars_;
  std::vector<std::uint32_t> fixed_queue_;
  std::vector<std::uint32_t> moved_;
  std::vector<float> cost_keep_;  // unary-like cost of t = 0 per graph node
  std::vector<float> cost_take_;  // ... of t = 1
  std::vector<std::uint32_t> touched_;
  std::vector<std::uint32_t> slot_begin_;
  std::vector<std::uint32_t> slot_fill_;
  std::vector<std::pair<std::uint32_t, float>> slot_members_;  // (node, weight) by clique
  std::vector<std::pair<int, float>> hub_members_;             // (graph node, capacity) of one term
  std::vector<std::uint32_t> changed_;
  std::vector<double> saved_rows_;
  std::unique_ptr<Graph> graph_;
};

}  // namespace

void ExpansionOptions::Check() const {
  if (max_sweeps < 1) throw Error("alpha-expansion options: at least one sweep is needed");
  if (hub_degree < 0) throw Error("alpha-expansion options: hub degree must be >= 0");
  if (!(candidate_margin >= 0.0F)) {
    throw Error("alpha-expansion options: candidate margin must be >= 0 (infinity = exact)");
  }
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
    ExpansionSolver solver(energy, options);
    solver.SetLabels(labels);
    const int num_labels = energy.num_labels();
    progress.BeginStage("alpha-expansion", static_cast<int64_t>(options.max_sweeps) * num_labels);
    // A move to alpha from a labelling it was already solved for cannot improve it (its result
    // was kept, or rejected as no better), so it is skipped until another move changes labels.
    // (With label pruning a kept move could grow by its new boundary; not worth a move.)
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
        const auto move_start = std::chrono::steady_clock::now();
        MoveResult move;
        if (num_labels == 2 && sweep == 0 && alpha == 1) {
          // With two labels the move to 1 from all-zero is the whole binary problem, solved
          // exactly by one cut (submodular: Potts and Robust P^N).
          std::vector<Label> binary(labels.size(), 0);
          solver.SetLabels(binary);
          move = solver.Move(1, binary);
          const double proposed = energy.Evaluate(binary);
          move.accepted = proposed < current && binary != labels;
          move.delta = proposed - current;
          if (move.accepted) labels.swap(binary);
          solver.SetLabels(labels);
        } else {
          move = solver.Move(alpha, labels);
        }
        summary.graph_nodes += move.graph_nodes;
        if (move.accepted) {
          current += move.delta;
          changed = true;
          ++summary.moves_accepted;
          ++version;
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
    current = energy.Evaluate(labels);  // the sum of move deltas, without their rounding
  }
  summary.final_energy = current;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace semap::crf
