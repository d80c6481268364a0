// Insertion of the six real KITTI HDL-64 scans of ../shared/data/kitti-mini (~124k points each,
// at their LiDAR-ICP poses) into Semap's semantic octree and, side by side at the same
// resolution, maximum range and options (discretize, lazy inner updates), into a plain
// octomap::OcTree with insertPointCloud: the baseline. Target (issue #9): semantic insertion
// with per-point class scores at most 1.3x the plain OcTree's time. One iteration builds a
// fresh tree from all six scans; counters: CPU ms per scan and the tree's memory.
// Run from the repository root (SEMAP_SHARED_DATA overrides ../shared/data).

#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>
#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "io/kitti.h"
#include "octree/octree_sequence.h"

namespace semap {
namespace {

constexpr double kMaxRangeM = 50;
constexpr int kClasses = 10;

struct Scans {
  std::vector<std::vector<Eigen::Vector3f>> world_points;
  std::vector<Eigen::Vector3d> origins;
  /// Per point: 0.7 on a class picked from its height, the rest spread evenly.
  std::vector<std::vector<float>> scores;
  std::vector<std::vector<std::uint8_t>> labels;
};

const Scans& KittiScans() {
  static const Scans scans = [] {
    const char* env = std::getenv("SEMAP_SHARED_DATA");
    const std::filesystem::path dir =
        std::filesystem::path(env != nullptr ? env : "../shared/data") / "kitti-mini";
    const Pose cam_from_velo =
        PoseFromMatrix34(ReadKittiCalib(dir / "calib.txt").velo_to_cam.value());
    const std::vector<Pose> poses = ReadKittiPoses(dir / "poses_estimated_by_lidar_icp.txt");
    Scans s;
    for (int i = 0; i < 6; ++i) {
      char name[32];
      std::snprintf(name, sizeof(name), "velodyne/%06d.bin", i);
      const Pose world_from_velo = poses[i] * cam_from_velo;
      std::vector<Eigen::Vector3f> points;
      std::vector<float> scores;
      std::vector<std::uint8_t> labels;
      for (const Eigen::Vector4f& p : ReadVelodyneScan(dir / name)) {
        points.push_back((world_from_velo * p.head<3>().cast<double>()).cast<float>());
        const int label = std::clamp(static_cast<int>(p.z() + 2), 0, kClasses - 1);
        labels.push_back(static_cast<std::uint8_t>(label));
        for (int l = 0; l < kClasses; ++l) scores.push_back(l == label ? 0.7F : 0.3F / 9);
      }
      s.world_points.push_back(std::move(points));
      s.origins.push_back(world_from_velo.translation());
      s.scores.push_back(std::move(scores));
      s.labels.push_back(std::move(labels));
    }
    return s;
  }();
  return scans;
}

/// Thread CPU time: the machine is shared, and both trees insert on one thread.
double CpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void Report(benchmark::State& state, double seconds, std::size_t bytes) {
  const double scans = static_cast<double>(state.iterations()) * 6;
  state.counters["ms_per_scan"] = 1000 * seconds / scans;
  state.counters["memory_MB"] = static_cast<double>(bytes) / 1e6;
}

void PlainOcTree(benchmark::State& state, double resolution_m) {
  const Scans& scans = KittiScans();
  double seconds = 0;
  std::size_t bytes = 0;
  for (auto _ : state) {
    const double start = CpuSeconds();
    octomap::OcTree tree(resolution_m);
    for (std::size_t i = 0; i < scans.world_points.size(); ++i) {
      octomap::Pointcloud cloud;
      for (const auto& p : scans.world_points[i]) cloud.push_back(p.x(), p.y(), p.z());
      const auto& o = scans.origins[i];
      tree.insertPointCloud(cloud, octomap::point3d(o.x(), o.y(), o.z()), kMaxRangeM, true, true);
    }
    tree.updateInnerOccupancy();
    seconds += CpuSeconds() - start;
    bytes = tree.memoryUsage();
  }
  Report(state, seconds, bytes);
}

enum class Labels { kNone, kScores, kClassIds };

void Semantic(benchmark::State& state, double resolution_m, Labels labels) {
  const Scans& scans = KittiScans();
  OctreeOptions options;
  options.resolution_m = resolution_m;
  options.max_range_m = kMaxRangeM;
  options.discretize = true;
  double seconds = 0;
  std::size_t bytes = 0;
  for (auto _ : state) {
    const double start = CpuSeconds();
    SemanticOctree octree(options, kClasses, "kitti10");
    for (std::size_t i = 0; i < scans.world_points.size(); ++i) {
      switch (labels) {
        case Labels::kNone:
          octree.Insert(scans.origins[i], scans.world_points[i]);
          break;
        case Labels::kScores:
          octree.Insert(scans.origins[i], scans.world_points[i], scans.scores[i]);
          break;
        case Labels::kClassIds:
          octree.InsertLabelled(scans.origins[i], scans.world_points[i], scans.labels[i]);
          break;
      }
    }
    octree.UpdateInner();
    seconds += CpuSeconds() - start;
    bytes = octree.MemoryBytes();
  }
  Report(state, seconds, bytes);
}

#define SEMAP_OCTREE_BENCH(name, ...) \
  BENCHMARK_CAPTURE(name, __VA_ARGS__)->Unit(benchmark::kMillisecond)->Iterations(2)

SEMAP_OCTREE_BENCH(PlainOcTree, 20cm, 0.20);
SEMAP_OCTREE_BENCH(Semantic, 20cm_unlabelled, 0.20, Labels::kNone);
SEMAP_OCTREE_BENCH(Semantic, 20cm_scores, 0.20, Labels::kScores);
SEMAP_OCTREE_BENCH(Semantic, 20cm_class_ids, 0.20, Labels::kClassIds);
SEMAP_OCTREE_BENCH(PlainOcTree, 8cm, 0.08);
SEMAP_OCTREE_BENCH(Semantic, 8cm_unlabelled, 0.08, Labels::kNone);
SEMAP_OCTREE_BENCH(Semantic, 8cm_scores, 0.08, Labels::kScores);
SEMAP_OCTREE_BENCH(Semantic, 8cm_class_ids, 0.08, Labels::kClassIds);

}  // namespace
}  // namespace semap
