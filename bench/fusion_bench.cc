// Integration throughput of Semap's TSDF (hashed 8^3 blocks, OpenMP over blocks) at 5 and
// 10 cm voxels on synthetic 1241x376 depth maps; when Open3D is found, fusion_open3d_bench.cc
// adds Open3D's ScalableTSDFVolume and VoxelBlockGrid (CPU) on the same frames and truncation.
// Target (issue: TSDF): at least 2x the frames per second of ScalableTSDFVolume.

#include <benchmark/benchmark.h>

#include "fusion/mesh_extraction.h"
#include "fusion/tsdf_volume.h"
#include "fusion_frames.h"
#include "synth/sequence.h"

namespace semap::bench {

const FusionFrames& BenchFrames() {
  static const FusionFrames frames = [] {
    constexpr int kFrames = 20;
    SynthOptions options;
    options.frames = kFrames;
    options.seed = 11;
    const SynthSequence sequence(options);
    FusionFrames f;
    f.camera = options.Camera();
    for (int i = 0; i < kFrames; ++i) {
      auto views = sequence.Render(i);
      cv::Mat depth = views.left.depth;
      depth.setTo(0, depth > kBenchMaxDepthM);
      f.depth.push_back(depth);
      f.color.push_back(views.left.color);
      f.world_from_cam.push_back(sequence.WorldFromLeft(i));
    }
    return f;
  }();
  return frames;
}

namespace {

TsdfOptions BenchOptions(double voxel_m) {
  TsdfOptions o;
  o.voxel_m = voxel_m;
  o.truncation_voxels = kBenchTruncationVoxels;
  o.max_depth_m = kBenchMaxDepthM;
  return o;
}

void SemapIntegrate(benchmark::State& state, double voxel_m) {
  const FusionFrames& f = BenchFrames();
  size_t blocks = 0;
  for (auto _ : state) {
    TsdfVolume volume(BenchOptions(voxel_m));
    for (size_t i = 0; i < f.depth.size(); ++i) {
      volume.Integrate(f.depth[i], f.color[i], f.camera, f.world_from_cam[i]);
    }
    blocks = volume.num_blocks();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(f.depth.size()));
  state.counters["blocks"] = static_cast<double>(blocks);
}

void SemapMesh(benchmark::State& state, double voxel_m, MeshMethod method) {
  const FusionFrames& f = BenchFrames();
  TsdfVolume volume(BenchOptions(voxel_m));
  for (size_t i = 0; i < f.depth.size(); ++i) {
    volume.Integrate(f.depth[i], f.color[i], f.camera, f.world_from_cam[i]);
  }
  size_t faces = 0;
  for (auto _ : state) {
    faces = ExtractMesh(BlockSource({&volume}), volume.Keys(), voxel_m, method).mesh.num_faces();
  }
  state.counters["faces"] = static_cast<double>(faces);
}

BENCHMARK_CAPTURE(SemapIntegrate, voxel_5cm, 0.05)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(SemapIntegrate, voxel_10cm, 0.10)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(SemapMesh, tetrahedra_5cm, 0.05, MeshMethod::kTetrahedra)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(SemapMesh, cubes_5cm, 0.05, MeshMethod::kCubes)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace semap::bench
