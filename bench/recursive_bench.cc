// The recursive labeller per 1241x376 synthetic frame on ONE core (OpenCV limited to one
// thread): each stage alone (own SLIC, features, k-NN, MST, tree BP) and the whole labeller on
// consecutive frames with perfect poses; OpenCV ximgproc's SLIC at the same region size as the
// superpixel baseline. The model is trained on a 60-frame sequence of another seed (36,847
// samples, as the docs/results.md accuracy table), written to a temporary folder; the k-NN runs
// exact (Arg 0) and with the default approximation (Arg 4) in the same run.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/slic.hpp>

#include "io/dataset.h"
#include "recursive/recursive_sequence.h"
#include "recursive/spanning_tree.h"
#include "synth/sequence.h"

namespace semap {
namespace {

constexpr int kTestFrames = 8;

struct BenchData {
  RecursiveModel model;
  std::vector<SynthSequence::StereoFrame> frames;
  std::vector<Pose> poses;
  PinholeCamera camera;
};

const BenchData& Data() {
  static const BenchData data = [] {
    cv::setNumThreads(1);
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / "semap_recursive_bench_60";
    SynthOptions train;
    train.frames = 60;
    train.seed = 11;
    train.moving_vehicles = true;
    if (!std::filesystem::exists(dir / "synth.json"))
      WriteSynthSequence(train, dir, NullProgress());
    BenchData d;
    nlohmann::json report;
    RecursiveTrainOptions options;
    d.model = TrainRecursiveModel(Dataset::Open(dir), {}, options, report, NullProgress());
    SynthOptions test = train;
    test.seed = 23;
    test.frames = kTestFrames;
    const SynthSequence sequence(test);
    for (int i = 0; i < kTestFrames; ++i) {
      d.frames.push_back(sequence.Render(i));
      d.poses.push_back(sequence.WorldFromLeft(i));
    }
    d.camera = test.Camera();
    return d;
  }();
  return data;
}

void BM_OwnSlic(benchmark::State& state) {
  const BenchData& d = Data();
  SuperpixelOptions o;
  int count = 0;
  for (auto _ : state) count = ComputeSuperpixels(d.frames[0].left.color, o).count;
  state.counters["superpixels"] = count;
}
BENCHMARK(BM_OwnSlic)->Unit(benchmark::kMillisecond);

// Baseline: OpenCV ximgproc SLIC at full resolution, same region size, its default 10 iterations.
void BM_XimgprocSlic(benchmark::State& state) {
  const BenchData& d = Data();
  int count = 0;
  for (auto _ : state) {
    cv::Mat lab;
    cv::cvtColor(d.frames[0].left.color, lab, cv::COLOR_BGR2Lab);
    auto slic = cv::ximgproc::createSuperpixelSLIC(lab, cv::ximgproc::SLIC, 24, 10.0F);
    slic->iterate(static_cast<int>(state.range(0)));
    slic->enforceLabelConnectivity();
    count = slic->getNumberOfSuperpixels();
  }
  state.counters["superpixels"] = count;
}
BENCHMARK(BM_XimgprocSlic)->Arg(4)->Arg(10)->Unit(benchmark::kMillisecond);

void BM_Features(benchmark::State& state) {
  const BenchData& d = Data();
  const Superpixels sp = ComputeSuperpixels(d.frames[0].left.color, {});
  int nodes = 0;
  for (auto _ : state) {
    nodes =
        ComputeFrameNodes(d.frames[0].left.color, d.frames[0].left.depth, d.camera, sp, {}).size();
  }
  state.counters["nodes"] = nodes;
}
BENCHMARK(BM_Features)->Unit(benchmark::kMillisecond);

void BM_Knn(benchmark::State& state) {
  const BenchData& d = Data();
  const Superpixels sp = ComputeSuperpixels(d.frames[0].left.color, {});
  const FrameNodes nodes =
      ComputeFrameNodes(d.frames[0].left.color, d.frames[0].left.depth, d.camera, sp, {});
  const KnnClassifier knn(d.model, static_cast<float>(state.range(0)));
  std::vector<float> p(d.model.num_labels);
  for (auto _ : state) {
    for (const FeatureVector& f : nodes.features) knn.Posterior(f, p);
    benchmark::DoNotOptimize(p.data());
  }
  state.counters["samples"] = d.model.samples.size();
  state.counters["nodes"] = nodes.size();
}
BENCHMARK(BM_Knn)->Arg(0)->Arg(4)->Unit(benchmark::kMillisecond);

void BM_Mst(benchmark::State& state) {
  const BenchData& d = Data();
  const Superpixels sp = ComputeSuperpixels(d.frames[0].left.color, {});
  const FrameNodes nodes =
      ComputeFrameNodes(d.frames[0].left.color, d.frames[0].left.depth, d.camera, sp, {});
  std::vector<Eigen::Vector3f> points = nodes.centroid;
  // Recursive size: the previous frame's nodes double the point count.
  if (state.range(0) == 2)
    points.insert(points.end(), nodes.centroid.begin(), nodes.centroid.end());
  for (auto _ : state) benchmark::DoNotOptimize(EuclideanMst(points).data());
  state.counters["points"] = points.size();
}
BENCHMARK(BM_Mst)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// The whole labeller over consecutive frames (recursive), per-stage means as counters (ms).
void BM_RecursiveLabeller(benchmark::State& state) {
  const BenchData& d = Data();
  RecursiveOptions o;
  o.recursive = state.range(0) == 1;
  RecursiveLabeller labeller(d.model, o);
  RecursiveTimings sum;
  int frames = 0, i = 0;
  for (auto _ : state) {
    const auto& f = d.frames[i];
    const FrameLabelling l = labeller.Label(f.left.color, f.left.depth, d.camera, d.poses[i]);
    if (i > 0) {  // the first frame of each pass has no previous frame
      sum.superpixels += l.ms.superpixels;
      sum.features += l.ms.features;
      sum.knn += l.ms.knn;
      sum.mst += l.ms.mst;
      sum.bp += l.ms.bp;
      ++frames;
    }
    if (++i == kTestFrames) {
      i = 0;
      labeller.Reset();
    }
  }
  const double n = std::max(1, frames);
  state.counters["superpixels_ms"] = sum.superpixels / n;
  state.counters["features_ms"] = sum.features / n;
  state.counters["knn_ms"] = sum.knn / n;
  state.counters["mst_ms"] = sum.mst / n;
  state.counters["bp_ms"] = sum.bp / n;
}
BENCHMARK(BM_RecursiveLabeller)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(3.0);

}  // namespace
}  // namespace semap
