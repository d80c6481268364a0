#pragma once
// The street-level image CRF (METHODS.md section 4): pixels of a 4- or 8-connected grid,
// unaries -log p from a classifier's class scores, a contrast-sensitive Potts pairwise term
//   g(i,j) = theta_p + theta_v exp(-theta_beta ||I_i - I_j||^2),
// optionally class-weighted (a boundary between classes a and b costs g(i,j) (lambda_a +
// lambda_b) / 2, crf/energy.h), so that thin classes are not smoothed away,
// and Robust P^N potentials over the segments of several unsupervised mean-shift
// segmentations, minimised by alpha-expansion (crf/alpha_expansion.h).

#include <opencv2/core/mat.hpp>
#include <vector>

#include "core/progress.h"
#include "crf/alpha_expansion.h"
#include "io/class_scores.h"
#include "segmentation/superpixels.h"

namespace semap {

struct ImageCrfOptions {
  int neighbourhood = 8;          ///< 4 or 8; diagonal edges are weighted by 1/sqrt(2)
  float unary_weight = 1.0F;      ///< multiplies -log p
  float min_probability = 1e-3F;  ///< p is clamped here before the log (bounded unaries)
  float theta_p = 0.5F;           ///< contrast-independent Potts cost
  float theta_v = 4.0F;           ///< contrast-dependent Potts cost
  /// 0 = from the image: 1 / (2 mean ||I_i - I_j||^2) over neighbouring pixels (colour in
  /// 8-bit units).
  float theta_beta = 0.0F;
  /// lambda per class of the scores (class-weighted Potts); empty = 1 for every class.
  std::vector<float> boundary_costs;

  /// Robust P^N over the segments of these segmentations (empty = pairwise CRF only).
  std::vector<MeanShiftParams> segmentations = {
      {6.0, 10.0, 40, 0.5}, {9.0, 14.0, 80, 0.5}, {12.0, 20.0, 160, 0.5}};
  /// gamma_max = |c|^pn_size_exponent (pn_theta_p + pn_theta_v exp(-pn_theta_beta G(c))), G(c)
  /// the mean squared deviation of the segment's colour: uniform segments are trusted more.
  float pn_size_exponent = 0.8F;
  float pn_theta_p = 0.2F;
  float pn_theta_v = 0.5F;
  float pn_theta_beta = 0.005F;
  /// Q = pn_truncation * |c| (at most 0.5).
  float pn_truncation = 0.1F;

  /// Candidate margin 2: a pixel may take a label whose probability is at least e^-2 (14 %) of
  /// its most probable one's, or one of its neighbours' labels, or the dominant label of one of
  /// its segments. One sweep over the labels, from the solution of the energy restricted to 4x4
  /// and then 2x2 blocks (coarse_levels). Measured in bench/crf_bench.cc (docs/results.md, "Image
  /// CRF speed"), against the earlier settings (margin 3, 3 sweeps from the unary argmin), with
  /// P^N: 2.8-3x faster on CamVid model scores (480x360 and 1241x376) with the final energy
  /// within 0.05 %, 1.6-3.3x on synthetic scores within 0.1 %.
  crf::ExpansionOptions expansion = {.max_sweeps = 1, .candidate_margin = 2.0F};
  /// Coarse-to-fine: solve the energy restricted to 2x2 blocks first (crf/coarsen.h), this
  /// many times coarser, each level starting from the next coarser one's solution, and expand
  /// the pixels from there. 0 = expand the pixels from the unary argmin.
  int coarse_levels = 2;

  /// Throws semap::Error explaining the first unusable option.
  void Check() const;
  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("neighbourhood", self.neighbourhood);
    v("unary_weight", self.unary_weight);
    v("min_probability", self.min_probability);
    v("theta_p", self.theta_p);
    v("theta_v", self.theta_v);
    v("theta_beta", self.theta_beta);
    v("boundary_costs", self.boundary_costs);
    v("segmentations", self.segmentations);
    v("pn_size_exponent", self.pn_size_exponent);
    v("pn_theta_p", self.pn_theta_p);
    v("pn_theta_v", self.pn_theta_v);
    v("pn_theta_beta", self.pn_theta_beta);
    v("pn_truncation", self.pn_truncation);
    v("expansion", self.expansion);
    v("coarse_levels", self.coarse_levels);
  }
};

struct ImageCrfResult {
  cv::Mat labels;  ///< CV_8UC1 label indices
  /// The whole minimisation: initial_energy is the unary argmin's, seconds include the coarse
  /// levels; the per-move entries are the pixel level's.
  crf::ExpansionSummary expansion;
  crf::Energy::Parts final_parts;
  double build_seconds = 0.0;         ///< energy construction (without segmentations)
  double segmentation_seconds = 0.0;  ///< mean-shift segmentations
  int cliques = 0;
};

/// Builds the image energy; `segments` are segment-id images (CV_32SC1) of the same size, one
/// per segmentation, from which Robust P^N cliques are made (may be empty).
crf::Energy BuildImageEnergy(const ClassScores& scores, const cv::Mat& bgr,
                             const std::vector<cv::Mat>& segments, const ImageCrfOptions& options);

/// Minimises an image energy over width x height pixels as LabelImageCrf does: coarse-to-fine
/// when options.coarse_levels > 0, then alpha-expansion over the pixels. `labels` gets one label
/// per pixel.
crf::ExpansionSummary MinimiseImageEnergy(const crf::Energy& energy, int width, int height,
                                          const ImageCrfOptions& options,
                                          std::vector<crf::Label>& labels,
                                          Progress& progress = NullProgress());

/// Labels one image: segmentations (when options.segmentations is not empty), energy, and
/// alpha-expansion from the unary argmin. `bgr` is CV_8UC3 of the scores' size.
ImageCrfResult LabelImageCrf(const ClassScores& scores, const cv::Mat& bgr,
                             const ImageCrfOptions& options, Progress& progress = NullProgress());

}  // namespace semap
