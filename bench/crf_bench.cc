// The image CRF on one core: its minimisation (segmentation/image_crf.h's MinimiseImageEnergy)
// under several solver settings, with the contrast-sensitive Potts term alone and with Robust P^N
// over three mean-shift segmentations; building the energy; the segmentations; and the baseline
// of one plain Boykov-Kolmogorov max-flow over the same 8-connected grid. Targets: expansion with
// P^N at most 1.5 s per 1241x376 frame (issue #6), and about 0.55 s per 480x360 CamVid image on
// a CamVid model's uncertain scores (issue #20). Read the CPU column (one thread throughout).
//
// Synthetic scenes at the KITTI size (1241 x 376, 13 labels of road13), first argument:
//  0 "forest": the class scores of a texton forest (defaults of `semap train`) trained on 8
//    frames of synthetic seed 1 and run on frame 20 of seed 2;
//  1 "noisy", the hard case: the frame's ground truth corrupted by spatially smooth noise
//    (Gaussian noise per class blurred over ~10 px, classes under 1 % dropped), so that the
//    unary argmin is wrong in large blobs.
// CamVid (BM_CamvidCrf, BM_CamvidPlainMaxflow): every image of SEMAP_BENCH_CAMVID_IMAGES with
// its scores SEMAP_BENCH_CAMVID_SCORES/<stem>.npz (camvid11, e.g. `semap label` with a CamVid
// model on a held-out drive); skipped with a message when unset.
// Counters: accuracy of the unary argmin and of the CRF, final energy, graph nodes.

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
#include "io/image_io.h"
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

// Solver settings (the last benchmark argument): 0 exact expansion (3 sweeps); 1 the image CRF's
// settings before issue #20 (candidate margin 3, 3 sweeps); 2 margin 2, 1 sweep; 3 the current
// defaults (margin 2, 1 sweep, 2 coarse levels); 4 margin 3, 1 sweep, 2 coarse levels.
semap::ImageCrfOptions Solver(std::int64_t which) {
  struct Setting {
    int sweeps;
    float margin;
    int coarse_levels;
  };
  constexpr float kExact = std::numeric_limits<float>::infinity();
  const semap::ImageCrfOptions defaults;
  const Setting kSettings[] = {
      {3, kExact, 0},
      {3, 3.0F, 0},
      {1, 2.0F, 0},
      {defaults.expansion.max_sweeps, defaults.expansion.candidate_margin, defaults.coarse_levels},
      {1, 3.0F, 2}};
  const Setting& setting = kSettings[which];
  semap::ImageCrfOptions o;
  o.expansion = {.max_sweeps = setting.sweeps, .candidate_margin = setting.margin};
  o.coarse_levels = setting.coarse_levels;
  return o;
}

// Arguments: scene, with Robust P^N (0/1), solver settings.
void BM_Expansion(benchmark::State& state) {
  omp_set_num_threads(1);
  const Scene& scene = TheScene(static_cast<int>(state.range(0)));
  const bool robust_pn = state.range(1) != 0;
  const semap::ImageCrfOptions options = Solver(state.range(2));
  const std::vector<cv::Mat> none;
  const semap::crf::Energy energy =
      semap::BuildImageEnergy(scene.scores, scene.bgr, robust_pn ? scene.segments : none, options);
  semap::crf::ExpansionSummary summary;
  std::vector<semap::crf::Label> labels;
  for (auto _ : state) {
    summary = semap::MinimiseImageEnergy(energy, scene.bgr.cols, scene.bgr.rows, options, labels);
  }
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
  state.counters["graph_nodes"] = static_cast<double>(summary.graph_nodes);
  state.counters["unary_acc_pct"] =
      100.0 * Accuracy(ToImage(energy.UnaryArgmin(), scene.bgr.size()), scene.truth);
  state.counters["crf_acc_pct"] = 100.0 * Accuracy(ToImage(labels, scene.bgr.size()), scene.truth);
}
BENCHMARK(BM_Expansion)
    ->ArgNames({"scene", "pn", "solver"})
    ->ArgsProduct({{0, 1}, {0, 1}, {0, 1, 2, 3, 4}})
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

// One binary cut (label 0 against the rest) over an energy's Potts edges, graph built and
// solved: what one expansion move over every pixel costs without higher-order terms.
double PlainMaxflow(const semap::crf::Energy& energy) {
  using Graph = maxflow::Graph<float, float, float>;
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
  return graph.maxflow();
}

// Baseline of the synthetic scenes.
void BM_PlainMaxflowBaseline(benchmark::State& state) {
  const Scene& scene = TheScene(static_cast<int>(state.range(0)));
  const std::vector<cv::Mat> none;
  const semap::crf::Energy energy = semap::BuildImageEnergy(scene.scores, scene.bgr, none, {});
  for (auto _ : state) benchmark::DoNotOptimize(PlainMaxflow(energy));
}
BENCHMARK(BM_PlainMaxflowBaseline)
    ->ArgName("scene")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);

// The CamVid images and scores of the environment (empty when unset).
const std::vector<Scene>& CamvidScenes() {
  static const std::vector<Scene> scenes = [] {
    std::vector<Scene> out;
    const char* images = std::getenv("SEMAP_BENCH_CAMVID_IMAGES");
    const char* scores = std::getenv("SEMAP_BENCH_CAMVID_SCORES");
    if (images == nullptr || scores == nullptr) return out;
    for (const std::filesystem::path& image : semap::ListImageFiles(images)) {
      Scene s;
      s.bgr = semap::ReadImage(image, semap::ImageMode::kColor);
      s.scores = semap::ReadClassScores(
          std::filesystem::path(scores) / (image.stem().string() + ".npz"), 11);
      for (const auto& params : semap::ImageCrfOptions().segmentations) {
        s.segments.push_back(semap::MeanShiftSegments(s.bgr, params));
      }
      out.push_back(std::move(s));
    }
    return out;
  }();
  return scenes;
}

// Arguments: with Robust P^N (0/1), solver settings. Time per image (the mean over the set).
void BM_CamvidCrf(benchmark::State& state) {
  omp_set_num_threads(1);
  const auto& scenes = CamvidScenes();
  if (scenes.empty()) {
    state.SkipWithError("set SEMAP_BENCH_CAMVID_IMAGES and SEMAP_BENCH_CAMVID_SCORES");
    return;
  }
  const semap::ImageCrfOptions options = Solver(state.range(1));
  std::vector<semap::crf::Energy> energies;
  const std::vector<cv::Mat> none;
  for (const Scene& s : scenes) {
    energies.push_back(
        semap::BuildImageEnergy(s.scores, s.bgr, state.range(0) != 0 ? s.segments : none, options));
  }
  double energy = 0.0;
  std::vector<semap::crf::Label> labels;
  for (auto _ : state) {
    energy = 0.0;
    for (std::size_t k = 0; k < scenes.size(); ++k) {
      energy += semap::MinimiseImageEnergy(energies[k], scenes[k].bgr.cols, scenes[k].bgr.rows,
                                           options, labels)
                    .final_energy;
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(scenes.size()));
  state.counters["images"] = static_cast<double>(scenes.size());
  state.counters["mean_energy"] = energy / static_cast<double>(scenes.size());
  state.counters["s_per_image"] = benchmark::Counter(
      static_cast<double>(scenes.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_CamvidCrf)
    ->ArgNames({"pn", "solver"})
    ->ArgsProduct({{0, 1}, {1, 3, 4}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// Baseline of the CamVid set, per image.
void BM_CamvidPlainMaxflow(benchmark::State& state) {
  const auto& scenes = CamvidScenes();
  if (scenes.empty()) {
    state.SkipWithError("set SEMAP_BENCH_CAMVID_IMAGES and SEMAP_BENCH_CAMVID_SCORES");
    return;
  }
  std::vector<semap::crf::Energy> energies;
  for (const Scene& s : scenes)
    energies.push_back(semap::BuildImageEnergy(s.scores, s.bgr, {}, {}));
  for (auto _ : state) {
    for (const auto& e : energies) benchmark::DoNotOptimize(PlainMaxflow(e));
  }
  state.counters["s_per_image"] = benchmark::Counter(
      static_cast<double>(scenes.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_CamvidPlainMaxflow)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
