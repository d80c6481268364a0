#include "segmentation/image_crf.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <string>

#include "core/error.h"
#include "crf/coarsen.h"
#include "segmentation/superpixels.h"

namespace semap {

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// Alpha-expansion on a width x height grid energy from the solution of its 2x2-block energy,
// recursively `levels` deep. A block's unary sums four pixels', so the candidate margin grows
// with it. The summary covers every level.
crf::ExpansionSummary CoarseToFine(const crf::Energy& energy, int width, int height, int levels,
                                   crf::ExpansionOptions expansion, std::vector<crf::Label>& labels,
                                   Progress& progress) {
  labels.clear();
  crf::ExpansionSummary coarse_summary;
  const bool coarse = levels > 0 && width > 1 && height > 1;
  if (coarse) {
    const auto start = Clock::now();
    const std::vector<std::uint32_t> blocks = crf::GridBlocks(width, height);
    const int coarse_width = (width + 1) / 2, coarse_height = (height + 1) / 2;
    const crf::Energy coarse_energy =
        crf::CoarsenEnergy(energy, blocks, coarse_width * coarse_height);
    crf::ExpansionOptions coarse_expansion = expansion;
    coarse_expansion.candidate_margin *= 4.0F;
    std::vector<crf::Label> coarse_labels;
    coarse_summary = CoarseToFine(coarse_energy, coarse_width, coarse_height, levels - 1,
                                  coarse_expansion, coarse_labels, progress);
    labels.resize(blocks.size());
    for (std::size_t i = 0; i < blocks.size(); ++i) labels[i] = coarse_labels[blocks[i]];
    coarse_summary.seconds = Seconds(start);
  }
  crf::ExpansionSummary summary = crf::AlphaExpansion(energy, labels, expansion, progress);
  if (coarse) {
    summary.initial_energy = energy.Evaluate(energy.UnaryArgmin());
    summary.seconds += coarse_summary.seconds;
    summary.graph_nodes += coarse_summary.graph_nodes;
  }
  return summary;
}

}  // namespace

void ImageCrfOptions::Check() const {
  auto fail = [](const std::string& m) { throw Error("image CRF options: " + m); };
  if (neighbourhood != 4 && neighbourhood != 8) fail("neighbourhood must be 4 or 8");
  if (!(unary_weight > 0)) fail("unary weight must be > 0");
  if (!(min_probability > 0 && min_probability < 1)) fail("minimum probability must be in (0, 1)");
  if (!(theta_p >= 0 && theta_v >= 0 && theta_beta >= 0)) fail("Potts weights must be >= 0");
  for (const float c : boundary_costs) {
    if (!(c >= 0 && std::isfinite(c))) fail("boundary costs must be finite and >= 0");
  }
  if (!(pn_truncation > 0 && pn_truncation <= 0.5F)) fail("P^N truncation must be in (0, 0.5]");
  if (!(pn_theta_p >= 0 && pn_theta_v >= 0 && pn_theta_beta >= 0 && pn_size_exponent >= 0)) {
    fail("P^N weights must be >= 0");
  }
  for (const MeanShiftParams& s : segmentations) {
    if (!(s.spatial_radius >= 1 && s.colour_radius >= 1)) fail("mean-shift radii must be >= 1");
    if (!(s.scale > 0.05 && s.scale <= 1)) fail("mean-shift scale must be in (0.05, 1]");
  }
  expansion.Check();
  if (coarse_levels < 0 || coarse_levels > 4) fail("coarse levels must be in [0, 4]");
}

crf::Energy BuildImageEnergy(const ClassScores& scores, const cv::Mat& bgr,
                             const std::vector<cv::Mat>& segments, const ImageCrfOptions& options) {
  const int w = scores.width;
  const int h = scores.height;
  const int labels = scores.num_labels;
  SEMAP_CHECK(bgr.type() == CV_8UC3 && bgr.cols == w && bgr.rows == h)
      << "image CRF: image " << bgr.cols << "x" << bgr.rows << " vs scores " << w << "x" << h;
  if (!options.boundary_costs.empty() &&
      options.boundary_costs.size() != static_cast<std::size_t>(labels)) {
    throw Error("image CRF: " + std::to_string(options.boundary_costs.size()) +
                " boundary costs for scores of " + std::to_string(labels) + " classes");
  }
  crf::Energy energy(w * h, labels);
  energy.SetBoundaryCosts(options.boundary_costs);

  auto unaries = energy.unaries();
  const float floor = options.min_probability;
  for (std::size_t k = 0; k < unaries.size(); ++k) {
    unaries[k] = -options.unary_weight * std::log(std::max(scores.p[k], floor));
  }

  // Neighbour offsets: right, down, then the two diagonals for 8-connectivity.
  struct Offset {
    int dx, dy;
    float scale;
  };
  std::vector<Offset> offsets = {{1, 0, 1.0F}, {0, 1, 1.0F}};
  if (options.neighbourhood == 8) {
    offsets.push_back({1, 1, static_cast<float>(M_SQRT1_2)});
    offsets.push_back({-1, 1, static_cast<float>(M_SQRT1_2)});
  }
  float beta = options.theta_beta;
  if (beta == 0.0F) {
    double sum = 0.0;
    long long pairs = 0;
    for (int y = 0; y + 1 < h; ++y) {
      const auto* row = bgr.ptr<cv::Vec3b>(y);
      const auto* below = bgr.ptr<cv::Vec3b>(y + 1);
      for (int x = 0; x + 1 < w; ++x) {
        sum += ColourDistanceSquared(row[x], row[x + 1]) + ColourDistanceSquared(row[x], below[x]);
        pairs += 2;
      }
    }
    beta = sum > 0 ? static_cast<float>(pairs / (2.0 * sum)) : 0.0F;
  }
  energy.ReserveEdges(static_cast<std::size_t>(w) * h * offsets.size());
  for (int y = 0; y < h; ++y) {
    const auto* row = bgr.ptr<cv::Vec3b>(y);
    for (const Offset& o : offsets) {
      const int ny = y + o.dy;
      if (ny >= h) continue;
      const auto* next = bgr.ptr<cv::Vec3b>(ny);
      for (int x = std::max(0, -o.dx); x < w && x + o.dx < w; ++x) {
        const float d2 = static_cast<float>(ColourDistanceSquared(row[x], next[x + o.dx]));
        const float g = o.scale * (options.theta_p + options.theta_v * std::exp(-beta * d2));
        energy.AddPottsEdge(y * w + x, ny * w + x + o.dx, g);
      }
    }
  }

  std::vector<int> order;
  std::vector<int> start;
  for (const cv::Mat& ids : segments) {
    SEMAP_CHECK(ids.type() == CV_32SC1 && ids.cols == w && ids.rows == h)
        << "image CRF: segmentation of the wrong size or type";
    const int* id = ids.ptr<int>();
    const int count = *std::max_element(id, id + static_cast<std::ptrdiff_t>(w) * h) + 1;
    // Counting sort of pixels by segment.
    start.assign(count + 1, 0);
    for (int p = 0; p < w * h; ++p) ++start[id[p] + 1];
    std::partial_sum(start.begin(), start.end(), start.begin());
    order.resize(static_cast<std::size_t>(w) * h);
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (int p = 0; p < w * h; ++p) order[fill[id[p]]++] = p;
    for (int s = 0; s < count; ++s) {
      const std::span<const int> nodes(order.data() + start[s], order.data() + start[s + 1]);
      if (nodes.size() < 2) continue;
      cv::Vec3d mean(0, 0, 0);
      for (const int p : nodes) {
        const cv::Vec3b& c = bgr.at<cv::Vec3b>(p / w, p % w);
        mean += cv::Vec3d(c[0], c[1], c[2]);
      }
      mean /= static_cast<double>(nodes.size());
      double spread = 0.0;
      for (const int p : nodes) {
        const cv::Vec3b& c = bgr.at<cv::Vec3b>(p / w, p % w);
        spread += cv::norm(cv::Vec3d(c[0], c[1], c[2]) - mean, cv::NORM_L2SQR);
      }
      spread /= static_cast<double>(nodes.size());
      const double size = static_cast<double>(nodes.size());
      const double gamma =
          std::pow(size, options.pn_size_exponent) *
          (options.pn_theta_p + options.pn_theta_v * std::exp(-options.pn_theta_beta * spread));
      energy.AddRobustPn(nodes, static_cast<float>(gamma),
                         static_cast<float>(options.pn_truncation * size));
    }
  }
  return energy;
}

crf::ExpansionSummary MinimiseImageEnergy(const crf::Energy& energy, int width, int height,
                                          const ImageCrfOptions& options,
                                          std::vector<crf::Label>& labels, Progress& progress) {
  SEMAP_CHECK(static_cast<long long>(width) * height == energy.num_nodes())
      << "image CRF: " << width << "x" << height << " grid for " << energy.num_nodes() << " nodes";
  return CoarseToFine(energy, width, height, options.coarse_levels, options.expansion, labels,
                      progress);
}

ImageCrfResult LabelImageCrf(const ClassScores& scores, const cv::Mat& bgr,
                             const ImageCrfOptions& options, Progress& progress) {
  options.Check();
  ImageCrfResult result;
  auto start = Clock::now();
  std::vector<cv::Mat> segments;
  for (const MeanShiftParams& params : options.segmentations) {
    segments.push_back(MeanShiftSegments(bgr, params));
  }
  result.segmentation_seconds = Seconds(start);

  start = Clock::now();
  const crf::Energy energy = BuildImageEnergy(scores, bgr, segments, options);
  result.build_seconds = Seconds(start);
  result.cliques = static_cast<int>(energy.cliques().size());

  std::vector<crf::Label> labels;
  result.expansion =
      MinimiseImageEnergy(energy, scores.width, scores.height, options, labels, progress);
  result.final_parts = energy.EvaluateParts(labels);
  result.labels.create(scores.height, scores.width, CV_8UC1);
  std::transform(labels.begin(), labels.end(), result.labels.ptr<std::uint8_t>(),
                 [](crf::Label l) { return static_cast<std::uint8_t>(l); });
  return result;
}

}  // namespace semap
