// Rendering and writing one synthetic stereo frame at the KITTI size (1241 x 376): colour
// left/right, labels, colour labels, instances and depth, as WriteSynthSequence does. Target:
// 100 stereo frames in at most 60 s on a 2-core machine.

#include <benchmark/benchmark.h>

#include <filesystem>

#include "synth/sequence.h"

namespace {

void BM_SynthRenderAndWriteStereoFrame(benchmark::State& state) {
  semap::SynthOptions options;  // defaults: 100 frames, 1241 x 376, noise on
  const semap::SynthSequence sequence(options);
  const auto dir = std::filesystem::temp_directory_path() / "semap-bench-synth";
  sequence.WriteStatic(dir);
  int frame = 0;
  for (auto _ : state) {
    sequence.WriteFrame(frame, sequence.Render(frame), dir / "sequences/00");
    frame = (frame + 1) % sequence.num_frames();
  }
  state.counters["s_per_100_frames"] = benchmark::Counter(
      0.01 * state.iterations(), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_SynthRenderAndWriteStereoFrame)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(30);

void BM_SynthBuildWorld(benchmark::State& state) {
  const semap::SynthOptions options;
  for (auto _ : state) {
    const semap::SynthSequence sequence(options);
    benchmark::DoNotOptimize(sequence.world().SceneMesh().num_faces());
  }
}
BENCHMARK(BM_SynthBuildWorld)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
