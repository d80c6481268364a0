// The image CRF at the KITTI size (1241 x 376, 13 labels of road13), on one core: building the
// energy, alpha-expansion (at most 3 sweeps) with the contrast-sensitive Potts term alone and
// with Robust P^N over three mean-shift segmentations, the segmentations themselves, and the
// baseline of one plain Boykov-Kolmogorov max-flow over the same 8-connected grid.
// Targets (issue #6): expansion with P^N at most 1.5 s per frame.
//
// Unaries: the synthetic frame's ground truth corrupted by spatially smooth noise (Gaussian
// noise per class blurred over ~10 px, classes under 1 % dropped), so the unary argmin is wrong
// in blobs as a real classifier is; counters report its accuracy and the CRF's.

#include <benchmark/benchmark.h>
#include <maxflow/graph.h>
#include <omp.h>

#include <cstdio>
#include <cstdlib>
#include <opencv2/imgproc.hpp>
#include <random>

#include "segmentation/image_crf.h"
#include "synth/sequence.h"

namespace {

struct Scene {
  cv::Mat bgr;
  cv::Mat truth;
  semap::ClassScores scores;
  std::vector<cv::Mat> segments;
  semap::ImageCrfOptions options;
};

const Scene& TheScene() {
  static const Scene scene = [] {
    Scene s;
    semap::SynthOptions synth;
    synth.frames = 40;
    const semap::SynthSequence sequence(synth);
    const auto view = sequence.Render(20).left;
    s.bgr = view.color;
    s.truth = view.labels;
    const int labels = 13;
    s.scores = semap::ClassScores(s.bgr.cols, s.bgr.rows, labels);
    cv::RNG rng(17);
    std::vector<cv::Mat> noise(labels);
    for (int l = 0; l < labels; ++l) {
      noise[l].create(s.bgr.size(), CV_32FC1);
      rng.fill(noise[l], cv::RNG::NORMAL, 0.0, 1.0);
      cv::GaussianBlur(noise[l], noise[l], cv::Size(0, 0), 10.0);
      noise[l] *= 35.0;  // blurring by sigma shrinks the deviation to 1/(2 sqrt(pi) sigma)
    }
    for (int y = 0; y < s.bgr.rows; ++y) {
      for (int x = 0; x < s.bgr.cols; ++x) {
        auto p = s.scores.pixel(x, y);
        double sum = 0.0;
        for (int l = 0; l < labels; ++l) {
          const double logit =
              (l == s.truth.at<uchar>(y, x) ? 2.0 : 0.0) + noise[l].at<float>(y, x);
          p[l] = static_cast<float>(std::exp(logit));
          sum += p[l];
        }
        // Like a forest's leaf histograms: classes below 1 % get no mass at all.
        double kept = 0.0;
        for (float& v : p) {
          v = v / sum < 0.01 ? 0.0F : v;
          kept += v;
        }
        for (float& v : p) v = static_cast<float>(v / kept);
      }
    }
    for (const auto& params : s.options.segmentations) {
      s.segments.push_back(semap::MeanShiftSegments(s.bgr, params));
    }
    return s;
  }();
  return scene;
}

double Accuracy(const cv::Mat& labels, const cv::Mat& truth) {
  return static_cast<double>(cv::countNonZero(labels == truth)) /
         static_cast<double>(truth.total());
}

cv::Mat ToImage(const std::vector<semap::crf::Label>& labels, cv::Size size) {
  cv::Mat image(size, CV_8UC1);
  for (std::size_t k = 0; k < labels.size(); ++k) image.data[k] = static_cast<uchar>(labels[k]);
  return image;
}

void RunExpansion(benchmark::State& state, bool robust_pn) {
  omp_set_num_threads(1);
  const Scene& scene = TheScene();
  const std::vector<cv::Mat> none;
  const semap::crf::Energy energy = semap::BuildImageEnergy(
      scene.scores, scene.bgr, robust_pn ? scene.segments : none, scene.options);
  semap::crf::ExpansionSummary summary;
  std::vector<semap::crf::Label> labels;
  for (auto _ : state) {
    labels.clear();
    summary = semap::crf::AlphaExpansion(energy, labels, scene.options.expansion);
  }
  if (std::getenv("SEMAP_BENCH_VERBOSE") != nullptr) {
    for (std::size_t k = 0; k < summary.move_seconds.size(); ++k) {
      std::fprintf(stderr, "move %zu (label %zu): %.3f s, energy %.1f\n", k, k % 13,
                   summary.move_seconds[k], summary.energy_after_move[k]);
    }
  }
  state.counters["sweeps"] = summary.sweeps;
  state.counters["cliques"] = static_cast<double>(energy.cliques().size());
  state.counters["energy_drop_pct"] =
      100.0 * (summary.initial_energy - summary.final_energy) / summary.initial_energy;
  state.counters["unary_acc_pct"] =
      100.0 * Accuracy(ToImage(energy.UnaryArgmin(), scene.bgr.size()), scene.truth);
  state.counters["crf_acc_pct"] = 100.0 * Accuracy(ToImage(labels, scene.bgr.size()), scene.truth);
}

void BM_ExpansionPotts(benchmark::State& state) { RunExpansion(state, false); }
BENCHMARK(BM_ExpansionPotts)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

void BM_ExpansionPottsRobustPn(benchmark::State& state) { RunExpansion(state, true); }
BENCHMARK(BM_ExpansionPottsRobustPn)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

void BM_BuildEnergyRobustPn(benchmark::State& state) {
  const Scene& scene = TheScene();
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        semap::BuildImageEnergy(scene.scores, scene.bgr, scene.segments, scene.options));
  }
}
BENCHMARK(BM_BuildEnergyRobustPn)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

void BM_MeanShiftSegmentations(benchmark::State& state) {
  omp_set_num_threads(1);
  cv::setNumThreads(1);
  const Scene& scene = TheScene();
  for (auto _ : state) {
    for (const auto& params : scene.options.segmentations) {
      benchmark::DoNotOptimize(semap::MeanShiftSegments(scene.bgr, params));
    }
  }
  cv::setNumThreads(-1);
}
BENCHMARK(BM_MeanShiftSegmentations)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

// Baseline: one binary cut (label 0 against the rest) over the same Potts grid, graph built
// and solved, which is what a single expansion move costs at most.
void BM_PlainMaxflowBaseline(benchmark::State& state) {
  const Scene& scene = TheScene();
  const std::vector<cv::Mat> none;
  const semap::crf::Energy energy =
      semap::BuildImageEnergy(scene.scores, scene.bgr, none, scene.options);
  using Graph = maxflow::Graph<float, float, float>;
  for (auto _ : state) {
    Graph graph(energy.num_nodes(), static_cast<int>(energy.edges().size()));
    graph.add_node(energy.num_nodes());
    for (int i = 0; i < energy.num_nodes(); ++i) {
      const auto u = energy.unary(i);
      float rest = u[1];
      for (int l = 2; l < energy.num_labels(); ++l) rest = std::min(rest, u[l]);
      graph.add_tweights(i, rest, u[0]);
    }
    for (const auto& e : energy.edges()) {
      graph.add_edge(static_cast<int>(e.i), static_cast<int>(e.j), e.weight, e.weight);
    }
    benchmark::DoNotOptimize(graph.maxflow());
  }
}
BENCHMARK(BM_PlainMaxflowBaseline)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);

}  // namespace
