// The image CRF at the KITTI size (1241 x 376, 13 labels of road13), on one core: alpha-expansion
// (at most 3 sweeps) with the contrast-sensitive Potts term alone and with Robust P^N over three
// mean-shift segmentations, exact and with the image CRF's label pruning (candidate margin);
// building the energy; the segmentations; and the baseline of one plain Boykov-Kolmogorov
// max-flow over the same 8-connected grid. Target (issue #6): expansion with P^N at most 1.5 s
// per frame. Read the CPU column (one thread throughout).
//
// Two scenes (first benchmark argument):
//  0 "forest": the real workload, the class scores of a texton forest (defaults of `semap
//    train`) trained on 8 frames of synthetic seed 1 and run on frame 20 of seed 2;
//  1 "noisy", the hard case: the frame's ground truth corrupted by spatially smooth noise
//    (Gaussian noise per class blurred over ~10 px, classes under 1 % dropped), so that the
//    unary argmin is wrong in large blobs.
// Counters: accuracy of the unary argmin and of the CRF, final energy, graph nodes and time per
// solved move.

#include <benchmark/benchmark.h>
#include <maxflow/graph.h>
#include <omp.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/label_set.h"
#include "io/class_scores.h"
#include "segmentation/image_crf.h"
#include "segmentation/segmentation_model.h"
#include "synth/sequence.h"

namespace {

constexpr int kTestFrame = 20;

struct Scene {
  cv::Mat bgr;
  cv::Mat truth;
  semap::ClassScores scores;
  std::vector<cv::Mat> segments;
};

semap::SynthSequence::StereoFrame RenderFrame(std::uint64_t seed, int frame) {
  semap::SynthOptions synth;
  synth.frames = 40;
  synth.seed = seed;
  const semap::SynthSequence sequence(synth);
  return sequence.Render(frame);
}

// Training takes ~15 s, so the scores are cached beside the executable (float32: the cached
// scores are the classifier's exactly); delete the file after changing the classifier.
semap::ClassScores ForestScores(const cv::Mat& bgr) {
  const std::filesystem::path cache =
      std::filesystem::read_symlink("/proc/self/exe").parent_path() / "crf_bench_forest_scores.npy";
  if (std::filesystem::exists(cache)) return semap::ReadClassScores(cache, 13);
  semap::SynthOptions synth;
  synth.frames = 40;
  synth.seed = 1;
  const semap::SynthSequence sequence(synth);
  std::vector<semap::TrainingImage> frames;
  for (int f = 0; f < 40; f += 5) {
    auto view = sequence.Render(f).left;
    frames.push_back({view.color, view.labels, std::nullopt, "seed 1 frame " + std::to_string(f)});
  }
  const semap::TrainingSet set{static_cast<int>(frames.size()), [&](int i) { return frames[i]; }};
  const semap::SegmentationModel model = semap::SegmentationModel::Train(
      set, semap::LabelSet::Load("road13"), {}, semap::NullProgress());
  semap::ClassScores scores = semap::Classify(model, bgr);
  semap::WriteClassScores(cache, scores, semap::ScoresEncoding::kFloat32);
  return scores;
}

semap::ClassScores NoisyScores(const cv::Mat& truth) {
  const int labels = 13;
  semap::ClassScores scores(truth.cols, truth.rows, labels);
  cv::RNG rng(17);
  std::vector<cv::Mat> noise(labels);
  for (int l = 0; l < labels; ++l) {
    noise[l].create(truth.size(), CV_32FC1);
    rng.fill(noise[l], cv::RNG::NORMAL, 0.0, 1.0);
    cv::GaussianBlur(noise[l], noise[l], cv::Size(0, 0), 10.0);
    noise[l] *= 35.0;  // blurring by sigma shrinks the deviation to 1/(2 sqrt(pi) sigma)
  }
  for (int y = 0; y < truth.rows; ++y) {
    for (int x = 0; x < truth.cols; ++x) {
      auto p = scores.pixel(x, y);
      double sum = 0.0;
      for (int l = 0; l < labels; ++l) {
        const double logit = (l == truth.at<uchar>(y, x) ? 2.0 : 0.0) + noise[l].at<float>(y, x);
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
  return scores;
}

const Scene& TheScene(int which) {
  static const std::vector<Scene> scenes = [] {
    const auto view = RenderFrame(2, kTestFrame).left;
    std::vector<Scene> s(2);
    s[0].bgr = view.color;
    s[0].truth = view.labels;
    for (const auto& params : semap::ImageCrfOptions().segmentations) {
      s[0].segments.push_back(semap::MeanShiftSegments(s[0].bgr, params));
    }
    s[1] = s[0];
    s[0].scores = ForestScores(view.color);
    s[1].scores = NoisyScores(view.labels);
    return s;
  }();
  return scenes[which];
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

// Arguments: scene, with Robust P^N (0/1), candidate margin in tenths of a nat (30 is the image
// CRF's default; -1: exact expansion).
void BM_Expansion(benchmark::State& state) {
  omp_set_num_threads(1);
  const Scene& scene = TheScene(static_cast<int>(state.range(0)));
  const bool robust_pn = state.range(1) != 0;
  const semap::ImageCrfOptions options;
  semap::crf::ExpansionOptions expansion = options.expansion;
  expansion.candidate_margin = state.range(2) < 0 ? std::numeric_limits<float>::infinity()
                                                  : static_cast<float>(state.range(2)) / 10.0F;
  const std::vector<cv::Mat> none;
  const semap::crf::Energy energy =
      semap::BuildImageEnergy(scene.scores, scene.bgr, robust_pn ? scene.segments : none, options);
  semap::crf::ExpansionSummary summary;
  std::vector<semap::crf::Label> labels;
  for (auto _ : state) {
    labels.clear();
    summary = semap::crf::AlphaExpansion(energy, labels, expansion);
  }
  int solved = 0;
  for (const double s : summary.move_seconds) solved += s > 0.0 ? 1 : 0;
  if (std::getenv("SEMAP_BENCH_VERBOSE") != nullptr) {
    for (std::size_t k = 0; k < summary.move_seconds.size(); ++k) {
      std::fprintf(stderr, "move %zu (label %zu): %.3f s, energy %.1f\n", k, k % 13,
                   summary.move_seconds[k], summary.energy_after_move[k]);
    }
  }
  state.counters["sweeps"] = summary.sweeps;
  state.counters["cliques"] = static_cast<double>(energy.cliques().size());
  state.counters["energy"] = summary.final_energy;
  state.counters["energy_drop_pct"] =
      100.0 * (summary.initial_energy - summary.final_energy) / summary.initial_energy;
  state.counters["nodes_per_move"] = static_cast<double>(summary.graph_nodes) / std::max(solved, 1);
  state.counters["ms_per_move"] = 1e3 * summary.seconds / std::max(solved, 1);
  state.counters["unary_acc_pct"] =
      100.0 * Accuracy(ToImage(energy.UnaryArgmin(), scene.bgr.size()), scene.truth);
  state.counters["crf_acc_pct"] = 100.0 * Accuracy(ToImage(labels, scene.bgr.size()), scene.truth);
}
BENCHMARK(BM_Expansion)
    ->ArgNames({"scene", "pn", "margin_x10"})
    ->ArgsProduct({{0, 1}, {0, 1}, {20, 30, 40, -1}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

void BM_BuildEnergyRobustPn(benchmark::State& state) {
  const Scene& scene = TheScene(0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(semap::BuildImageEnergy(scene.scores, scene.bgr, scene.segments, {}));
  }
}
BENCHMARK(BM_BuildEnergyRobustPn)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_MeanShiftSegmentations(benchmark::State& state) {
  omp_set_num_threads(1);
  cv::setNumThreads(1);
  const Scene& scene = TheScene(0);
  for (auto _ : state) {
    for (const auto& params : semap::ImageCrfOptions().segmentations) {
      benchmark::DoNotOptimize(semap::MeanShiftSegments(scene.bgr, params));
    }
  }
  cv::setNumThreads(-1);
}
BENCHMARK(BM_MeanShiftSegmentations)->Unit(benchmark::kMillisecond)->Iterations(2);

// Baseline: one binary cut (label 0 against the rest) over the scene's Potts grid, graph built
// and solved, which is what one expansion move over every pixel costs without higher-order
// terms.
void BM_PlainMaxflowBaseline(benchmark::State& state) {
  const Scene& scene = TheScene(static_cast<int>(state.range(0)));
  const std::vector<cv::Mat> none;
  const semap::crf::Energy energy = semap::BuildImageEnergy(scene.scores, scene.bgr, none, {});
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
BENCHMARK(BM_PlainMaxflowBaseline)
    ->ArgName("scene")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);

}  // namespace
