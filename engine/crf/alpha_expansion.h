#pragma once
// Alpha-expansion (Boykov, Veksler, Zabih 2001) for crf::Energy: each move lets every node keep
// its label or switch to alpha, solved exactly by one Boykov-Kolmogorov max-flow; Robust P^N
// cliques enter through two auxiliary nodes each (Kohli, Ladicky, Torr 2009). A move is kept
// only if it lowers the energy, so the energy never increases. Each move costs time in the
// nodes that may switch and their terms only, never a pass over the whole node set.

#include <limits>
#include <string>
#include <vector>

#include "core/progress.h"
#include "crf/energy.h"

namespace semap::crf {

struct ExpansionOptions {
  /// Sweeps over all labels; stops earlier when a whole sweep changes nothing. >= 1.
  int max_sweeps = 3;
  /// Fix nodes whose unary increase for alpha exceeds every possible pairwise/higher-order gain
  /// (exact: such nodes keep their label in every optimal move). Fixing cascades: a neighbour
  /// that keeps its label can no longer offer the gain of its edge. The graph then holds only
  /// the nodes that could switch.
  bool prune_dominated_nodes = true;
  /// Label pruning (approximate): a node may switch to alpha only when its unary for alpha is
  /// at most this much above its smallest unary, when it has an edge to a node at alpha, or
  /// when alpha is the dominant label of one of its cliques (so that boundaries and segments
  /// can still follow the pairwise and higher-order terms); otherwise it keeps its label in
  /// that move. Infinity = exact expansion. Moves are still kept only when they lower the
  /// energy, so the energy never increases. >= 0.
  float candidate_margin = std::numeric_limits<float>::infinity();
  /// Members per auxiliary node of a Robust P^N term: larger cliques get chained copies of
  /// their auxiliary node (same energy; Boykov-Kolmogorov slows down badly on nodes of
  /// thousands of arcs). 0 = one auxiliary node per term.
  int hub_degree = 24;

  /// Throws semap::Error explaining the first unusable option.
  void Check() const;
  /// The fields, for io/json_fields.h.
  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("max_sweeps", self.max_sweeps);
    v("prune_dominated_nodes", self.prune_dominated_nodes);
    v("candidate_margin", self.candidate_margin);
    v("hub_degree", self.hub_degree);
  }
};

struct ExpansionSummary {
  double initial_energy = 0.0;
  double final_energy = 0.0;
  /// Energy after each expansion move, in order (one entry per label per sweep).
  std::vector<double> energy_after_move;
  /// Seconds spent on each move (0 for a move skipped because nothing changed since).
  std::vector<double> move_seconds;
  int sweeps = 0;
  int moves_accepted = 0;
  /// Graph nodes built over all moves (after pruning, auxiliary nodes included), for reports.
  long long graph_nodes = 0;
  double seconds = 0.0;

  std::string BriefReport() const;
};

/// Minimises `energy` starting from `labels` (one per node; empty means the unary argmin).
/// Reports progress per move and can be cancelled through `progress`.
ExpansionSummary AlphaExpansion(const Energy& energy, std::vector<Label>& labels,
                                const ExpansionOptions& options = {},
                                Progress& progress = NullProgress());

}  // namespace semap::crf
