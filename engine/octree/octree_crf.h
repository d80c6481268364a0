#pragma once
// The hierarchical CRF on the octree (METHODS.md section 8). Every occupied leaf is a variable
// over the object classes, "free" and "unlabelled" (occupied, class unknown); free leaves stay
// free and are not variables. Unaries:
//
//   U(free)       = -log(1 - p_occ)
//   U(class l)    = -log p_occ + w (c_l - m)     c_l = -log q_l, q: the leaf's accumulated
//                                               scores normalised with a prior (uniform 1/K
//                                               without scores)
//   U(unlabelled) = -log p_occ + w (c_u - m)     c_u = log K - margin: a leaf with no scores (or
//                                               none above e^margin / K) stays unlabelled on
//                                               its own, by a margin its cliques easily beat
//
// with m = min(c_u, min_l c_l): the class terms only rank the labels of an occupied leaf, and
// its occupancy alone weighs occupied against free.
// Every internal node at the chosen depths (13 to 15 of 16 by default) is a Robust P^N clique
// over the occupied leaves below it, gamma_max = gamma_per_leaf * size, truncation Q = ratio *
// size: a leaf disagreeing with its clique's dominant class costs gamma_per_leaf / ratio, which
// pulls unlabelled leaves to the class of their neighbourhood and densifies the labelling.
// Solved by alpha-expansion (engine/crf); the result is stored as the tree's labels.

#include <nlohmann/json.hpp>
#include <vector>

#include "core/progress.h"
#include "crf/alpha_expansion.h"
#include "octree/semantic_octree.h"

namespace semap {

struct OctreeCrfOptions {
  /// Depths of the internal nodes forming cliques, each in [1, 15] (16 is the leaves).
  std::vector<int> clique_depths = {13, 14, 15};
  double gamma_per_leaf = 1.5;      ///< > 0
  double truncation_ratio = 0.3;    ///< (0, 0.5]; the energy clamps Q to half the clique
  double score_weight = 1.0;        ///< w, >= 0
  double unlabelled_margin = 0.05;  ///< in (0, log K)
  double score_prior = 1.0;         ///< pseudo-points spread evenly over the classes, > 0
  crf::ExpansionOptions expansion;

  /// Throws semap::Error explaining the first unusable option.
  void Check() const;
  nlohmann::json ToJson() const { return json::Write(*this); }
  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("clique_depths", self.clique_depths);
    v("gamma_per_leaf", self.gamma_per_leaf);
    v("truncation_ratio", self.truncation_ratio);
    v("score_weight", self.score_weight);
    v("unlabelled_margin", self.unlabelled_margin);
    v("score_prior", self.score_prior);
    v("expansion", self.expansion);
  }
};

struct OctreeCrfSummary {
  std::int64_t variables = 0;  ///< occupied leaves
  std::int64_t cliques = 0;
  double labelled_before_pct = 0;  ///< occupied leaves whose own unary picks a class
  double labelled_after_pct = 0;   ///< occupied leaves with a class after the CRF
  std::int64_t freed = 0;          ///< occupied leaves the CRF labelled free
  crf::ExpansionSummary expansion;
  nlohmann::json ToJson() const;
};

/// Builds the energy for `octree`, minimises it and stores the labels in the tree
/// (has_crf_labels() becomes true). Throws semap::Error on bad options, semap::Cancelled.
OctreeCrfSummary RunOctreeCrf(SemanticOctree& octree, const OctreeCrfOptions& options,
                              Progress& progress = NullProgress());

}  // namespace semap
