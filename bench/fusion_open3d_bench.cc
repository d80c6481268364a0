// Open3D 0.16 (Debian libopen3d-dev) on the frames and truncation of fusion_bench.cc:
// the legacy ScalableTSDFVolume (16^3 units, depth sampling stride 4) and the tensor
// VoxelBlockGrid on the CPU (16^3 blocks, float tsdf, uint16 weight and colour).

#include <benchmark/benchmark.h>
#include <open3d/core/EigenConverter.h>
#include <open3d/core/Tensor.h>
#include <open3d/geometry/RGBDImage.h>
#include <open3d/pipelines/integration/ScalableTSDFVolume.h>
#include <open3d/t/geometry/Image.h>
#include <open3d/t/geometry/VoxelBlockGrid.h>

#include <opencv2/imgproc.hpp>

#include "fusion_frames.h"

namespace semap::bench {
namespace {

namespace o3d = open3d;

o3d::geometry::Image ToOpen3d(const cv::Mat& image) {
  o3d::geometry::Image out;
  out.Prepare(image.cols, image.rows, image.channels(), static_cast<int>(image.elemSize1()));
  const cv::Mat contiguous = image.isContinuous() ? image : image.clone();
  std::memcpy(out.data_.data(), contiguous.data, out.data_.size());
  return out;
}

struct Open3dFrames {
  std::vector<o3d::geometry::RGBDImage> rgbd;
  o3d::camera::PinholeCameraIntrinsic intrinsic;
  std::vector<Eigen::Matrix4d> extrinsic;  ///< cam_from_world
};

const Open3dFrames& Frames() {
  static const Open3dFrames frames = [] {
    const FusionFrames& f = BenchFrames();
    Open3dFrames o;
    o.intrinsic.SetIntrinsics(f.camera.width, f.camera.height, f.camera.fx, f.camera.fy,
                              f.camera.cx, f.camera.cy);
    for (size_t i = 0; i < f.depth.size(); ++i) {
      cv::Mat rgb;
      cv::cvtColor(f.color[i], rgb, cv::COLOR_BGR2RGB);
      o.rgbd.emplace_back(ToOpen3d(rgb), ToOpen3d(f.depth[i]));
      o.extrinsic.push_back(f.world_from_cam[i].inverse().matrix());
    }
    return o;
  }();
  return frames;
}

void Open3dScalable(benchmark::State& state, double voxel_m) {
  const Open3dFrames& f = Frames();
  for (auto _ : state) {
    o3d::pipelines::integration::ScalableTSDFVolume volume(
        voxel_m, voxel_m * kBenchTruncationVoxels,
        o3d::pipelines::integration::TSDFVolumeColorType::RGB8);
    for (size_t i = 0; i < f.rgbd.size(); ++i)
      volume.Integrate(f.rgbd[i], f.intrinsic, f.extrinsic[i]);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(f.rgbd.size()));
}

void Open3dVoxelBlockGrid(benchmark::State& state, double voxel_m) {
  const Open3dFrames& f = Frames();
  const auto& m = f.intrinsic.intrinsic_matrix_;
  const o3d::core::Tensor intrinsic =
      o3d::core::Tensor::Init<double>({{m(0, 0), 0, m(0, 2)}, {0, m(1, 1), m(1, 2)}, {0, 0, 1}});
  std::vector<o3d::t::geometry::Image> depth, color;
  std::vector<o3d::core::Tensor> extrinsic;
  for (size_t i = 0; i < f.rgbd.size(); ++i) {
    depth.push_back(o3d::t::geometry::Image::FromLegacy(f.rgbd[i].depth_));
    // Float depth needs float colour (the kernels take (float, float) or (uint16, uint8)).
    color.push_back(o3d::t::geometry::Image::FromLegacy(f.rgbd[i].color_)
                        .To(o3d::core::Float32, false, 1.0 / 255));
    extrinsic.push_back(o3d::core::eigen_converter::EigenMatrixToTensor(f.extrinsic[i]));
  }
  const float trunc = static_cast<float>(kBenchTruncationVoxels);
  const float max_depth = static_cast<float>(kBenchMaxDepthM);
  for (auto _ : state) {
    state.PauseTiming();  // allocating the block memory up front is not integration
    o3d::t::geometry::VoxelBlockGrid grid(
        {"tsdf", "weight", "color"}, {o3d::core::Float32, o3d::core::UInt16, o3d::core::UInt16},
        {{1}, {1}, {3}}, static_cast<float>(voxel_m), 16, 10000, o3d::core::Device("CPU:0"));
    state.ResumeTiming();
    for (size_t i = 0; i < depth.size(); ++i) {
      const o3d::core::Tensor blocks =
          grid.GetUniqueBlockCoordinates(depth[i], intrinsic, extrinsic[i], 1.0f, max_depth, trunc);
      grid.Integrate(blocks, depth[i], color[i], intrinsic, extrinsic[i], 1.0f, max_depth, trunc);
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(f.rgbd.size()));
}

BENCHMARK_CAPTURE(Open3dScalable, voxel_5cm, 0.05)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(Open3dScalable, voxel_10cm, 0.10)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(Open3dVoxelBlockGrid, voxel_5cm, 0.05)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(Open3dVoxelBlockGrid, voxel_10cm, 0.10)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace semap::bench
