// Per-frame cost of visual odometry (features, matching, PnP, windowed bundle adjustment) on one
// core, beside the SGBM disparity of the same frames (the depth stage), on synthetic 1241x376
// stereo pairs. Targets (issue: visual odometry): odometry <= 100 ms per frame on one core.

#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "odometry/visual_odometry.h"
#include "stereo/consistency.h"
#include "stereo/disparity.h"
#include "stereo/refine.h"
#include "synth/sequence.h"

namespace semap {
namespace {

constexpr int kFrames = 40;

struct Frames {
  StereoRig rig;
  std::vector<Pose> world_from_left;
  std::vector<std::pair<cv::Mat, cv::Mat>> gray;
  std::vector<std::pair<cv::Mat, cv::Mat>> color;
};

const Frames& SyntheticFrames() {
  static const Frames frames = [] {
    SynthOptions options;
    options.frames = kFrames;
    options.seed = 11;
    const SynthSequence sequence(options);
    Frames f;
    f.rig = options.Rig();
    for (int i = 0; i < kFrames; ++i) {
      const auto views = sequence.Render(i);
      cv::Mat l, r;
      cv::cvtColor(views.left.color, l, cv::COLOR_BGR2GRAY);
      cv::cvtColor(views.right.color, r, cv::COLOR_BGR2GRAY);
      f.gray.emplace_back(l, r);
      f.color.emplace_back(views.left.color, views.right.color);
      f.world_from_left.push_back(sequence.WorldFromLeft(i));
    }
    return f;
  }();
  return frames;
}

void Odometry(benchmark::State& state, bool bundle_adjustment) {
  cv::setNumThreads(1);  // one core, as the target states
  const Frames& frames = SyntheticFrames();
  OdometryOptions options;
  options.bundle_adjustment = bundle_adjustment;
  for (auto _ : state) {
    StereoOdometry odometry(frames.rig, options);
    for (const auto& [left, right] : frames.gray)
      benchmark::DoNotOptimize(odometry.Track(left, right));
  }
  // Inverted rate: wall time / (value * iterations) = milliseconds per frame.
  state.counters["ms_per_frame"] =
      benchmark::Counter(kFrames / 1000.0, benchmark::Counter::kIsIterationInvariantRate |
                                               benchmark::Counter::kInvert);
}

void BM_OdometryWindowedBa(benchmark::State& state) { Odometry(state, true); }
void BM_OdometryFrameToFrame(benchmark::State& state) { Odometry(state, false); }

// OpenCV's SGBM alone (equiangular 0: its own parabola sub-pixel, the plain-SGBM baseline of
// the depth stage's timing), or read with the equiangular fit (1, the default).
void BM_SgbmDisparity(benchmark::State& state) {
  cv::setNumThreads(static_cast<int>(state.range(0)));
  const Frames& frames = SyntheticFrames();
  StereoOptions options;
  options.subpixel = state.range(1) == 1 ? StereoOptions::Subpixel::kEquiangular
                                         : StereoOptions::Subpixel::kParabola;
  int i = 0;
  for (auto _ : state) {
    const auto& [left, right] = frames.color[i++ % kFrames];
    benchmark::DoNotOptimize(ComputeSgbm(left, right, options));
  }
  cv::setNumThreads(-1);
}

// The whole stereo stage beside BM_SgbmDisparity: confidence (Arg 0), with thresholding and the
// background fill (Arg 1).
void BM_Stereo(benchmark::State& state) {
  cv::setNumThreads(1);
  const Frames& frames = SyntheticFrames();
  StereoOptions options;
  if (state.range(0) == 1) {
    options.refine.min_confidence = 0.1F;
    options.refine.fill = true;
  }
  int i = 0;
  for (auto _ : state) {
    const auto& [left, right] = frames.color[i++ % kFrames];
    benchmark::DoNotOptimize(ComputeStereo(left, right, options));
  }
  cv::setNumThreads(-1);
}

// The depth stage's multi-view test of one depth map against `k` frames on either side (Arg),
// one core: with BM_Stereo, the whole stage per frame.
void BM_DepthConsistency(benchmark::State& state) {
  const Frames& frames = SyntheticFrames();
  static const std::vector<PosedDepth> views = [&] {
    StereoOptions options;
    options.refine.min_confidence = 0.05F;
    std::vector<PosedDepth> v;
    for (int i = 0; i < kFrames; ++i) {
      const auto& [left, right] = frames.color[i];
      const RefinedDisparity stereo = ComputeStereo(left, right, options);
      const cv::Mat depth = DepthFromDisparity(stereo.disparity, frames.rig, options);
      v.push_back({depth, DepthSigma(depth, stereo.confidence, frames.rig, options.refine),
                   frames.world_from_left[i]});
    }
    return v;
  }();
  cv::setNumThreads(1);
  const int k = static_cast<int>(state.range(0));
  DepthConsistencyOptions options;
  options.neighbours = k;
  int i = k;
  for (auto _ : state) {
    std::vector<PosedDepth> neighbours;
    for (int j = i - k; j <= i + k; ++j) {
      if (j != i) neighbours.push_back(views[j]);
    }
    benchmark::DoNotOptimize(MakeDepthConsistent(views[i], neighbours, frames.rig.left, options));
    i = i + 1 < kFrames - k ? i + 1 : k;
  }
  cv::setNumThreads(-1);
}

BENCHMARK(BM_OdometryWindowedBa)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_OdometryFrameToFrame)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_SgbmDisparity)
    ->ArgsProduct({{1, 2}, {0, 1}})
    ->ArgNames({"threads", "equiangular"})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Stereo)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->ArgName("fill");
BENCHMARK(BM_DepthConsistency)->Arg(2)->Arg(4)->Unit(benchmark::kMillisecond)->ArgName("k");

}  // namespace
}  // namespace semap
