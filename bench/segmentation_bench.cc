// Unary classifier speed on 1241x376 synthetic frames, ONE core (OpenMP limited to 1 thread):
// features alone, the forest at stride 1 and 2, with and without depth cues; and, as the
// baseline the design was measured against, OpenCV's RTrees (same depth and tree count) asked
// per sample on the point features at stride 2.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cstdlib>
#include <opencv2/ml.hpp>

#include "segmentation/segmentation_model.h"
#include "synth/sequence.h"

namespace semap {
namespace {

constexpr int kTrainFrames = 6;

struct BenchData {
  std::vector<TrainingImage> frames;  ///< training frames, then the test frame last
  SegmentationModel model, depth_model;
};

const BenchData& Data() {
  static const BenchData data = [] {
    SynthOptions options;
    options.frames = kTrainFrames + 1;
    options.seed = 5;
    const SynthSequence sequence(options);
    BenchData d;
    const LabelSet labels = LabelSet::Load("road13");
    for (int i = 0; i <= kTrainFrames; ++i) {
      auto views = sequence.Render(i);
      TrainingImage t;
      t.image = views.left.color;
      t.labels = views.left.labels;
      t.depth = DepthCues{views.left.depth, options.Camera(), options.camera_height_m};
      t.source = "frame " + std::to_string(i);
      d.frames.push_back(std::move(t));
    }
    // The defaults, as `semap train` uses them, but more pixels per image so that the trees
    // reach the size of a model trained on a few hundred images (~130k nodes on CamVid).
    SegmentationOptions o;
    o.pixels_per_image = 40000;
    const TrainingSet with_depth{kTrainFrames, [&](int i) { return d.frames[i]; }};
    const TrainingSet without{kTrainFrames, [&](int i) {
                                TrainingImage t = d.frames[i];
                                t.depth.reset();
                                return t;
                              }};
    d.model = SegmentationModel::Train(without, labels, o, NullProgress());
    d.depth_model = SegmentationModel::Train(with_depth, labels, o, NullProgress());
    return d;
  }();
  return data;
}

void BM_Features(benchmark::State& state) {
  const BenchData& d = Data();
  omp_set_num_threads(1);
  const TrainingImage& t = d.frames.back();
  for (auto _ : state) {
    FeatureStack f = ComputeFeatures(t.image, d.model.textons(), d.model.features(), nullptr);
    benchmark::DoNotOptimize(f.point.data());
  }
}
BENCHMARK(BM_Features)->Unit(benchmark::kMillisecond);

void BM_Classify(benchmark::State& state) {
  const BenchData& d = Data();
  omp_set_num_threads(1);
  const bool depth = state.range(1) != 0;
  const TrainingImage& t = d.frames.back();
  const SegmentationModel& m = depth ? d.depth_model : d.model;
  for (auto _ : state) {
    ClassScores s = Classify(m, t.image, depth ? &*t.depth : nullptr, state.range(0));
    benchmark::DoNotOptimize(s.p.data());
  }
  state.counters["nodes"] = static_cast<double>(m.forest().nodes().size());
}
BENCHMARK(BM_Classify)
    ->ArgNames({"stride", "depth"})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({2, 1})
    ->Unit(benchmark::kMillisecond);

// A model file given in SEMAP_BENCH_SEGMENTATION_MODEL (e.g. one trained by `semap train` on
// CamVid: deeper trees than the synthetic one, or a network, which ignores the stride) on the
// same 1241x376 frame. A network runs one pass (scales 1) or the default test scales (3).
void BM_ClassifyModelFile(benchmark::State& state) {
  const char* path = std::getenv("SEMAP_BENCH_SEGMENTATION_MODEL");
  if (path == nullptr) {
    state.SkipWithError("set SEMAP_BENCH_SEGMENTATION_MODEL to a model file");
    return;
  }
  const SegmentationModel m = SegmentationModel::Load(path);
  const TrainingImage& t = Data().frames.back();
  const NetworkInference inference =
      state.range(1) == 1 ? NetworkInference{.scales = {1.0}} : NetworkInference{};
  omp_set_num_threads(1);
  for (auto _ : state) {
    ClassScores s =
        Classify(m, t.image, m.uses_depth() ? &*t.depth : nullptr, state.range(0), inference);
    benchmark::DoNotOptimize(s.p.data());
  }
  if (const Network* n = m.network()) {
    state.counters["parameters"] =
        static_cast<double>(Network::NumParameters(n->width(), n->num_classes()));
  } else {
    state.counters["nodes"] = static_cast<double>(m.forest().nodes().size());
  }
}
BENCHMARK(BM_ClassifyModelFile)
    ->ArgNames({"stride", "scales"})
    ->Args({1, 1})
    ->Args({2, 1})
    ->Args({2, 3})
    ->Unit(benchmark::kMillisecond);

// Baseline: OpenCV RTrees, 8 trees of depth 16 like the default forest, on the point channels
// of the same training pixels; predicted one sample at a time on the stride-2 grid (features
// excluded from the timing).
void BM_OpenCvRTreesStride2(benchmark::State& state) {
  const BenchData& d = Data();
  omp_set_num_threads(1);
  cv::setNumThreads(1);
  std::vector<FeatureStack> stacks;
  cv::Mat samples, responses;
  for (int i = 0; i <= kTrainFrames; ++i) {
    stacks.push_back(
        ComputeFeatures(d.frames[i].image, d.model.textons(), d.model.features(), nullptr));
  }
  for (int i = 0; i < kTrainFrames; ++i) {
    const FeatureStack& f = stacks[i];
    for (int y = 0; y < f.height; y += 13) {
      for (int x = 0; x < f.width; x += 13) {
        samples.push_back(
            cv::Mat(1, f.point_channels, CV_32F, const_cast<float*>(f.PointAt(x, y))));
        responses.push_back(static_cast<int>(d.frames[i].labels.at<uint8_t>(y, x)));
      }
    }
  }
  auto trees = cv::ml::RTrees::create();
  trees->setMaxDepth(16);
  trees->setMinSampleCount(16);
  trees->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER, 8, 0));
  trees->train(samples, cv::ml::ROW_SAMPLE, responses);
  const FeatureStack& f = stacks.back();
  for (auto _ : state) {
    double sum = 0;
    for (int y = 0; y < f.height; y += 2) {
      for (int x = 0; x < f.width; x += 2) {
        const cv::Mat s(1, f.point_channels, CV_32F, const_cast<float*>(f.PointAt(x, y)));
        sum += trees->predict(s);
      }
    }
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_OpenCvRTreesStride2)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace
}  // namespace semap
