// The ground map over more than 10 km: the real KITTI 00 trajectory (3.7 km, 4541 poses) driven
// `--laps` times (3 laps: 11.1 km, 13623 frames). Rendering the synthetic street costs ~0.4 s
// per frame, so the frame labels come from a flat labelled ground laid along the trajectory
// (road within 3.5 m of the driven path, pavement to 6.5 m, verge beyond, 10 % of the pixels
// replaced by a random class as labelling noise) seen through the frame's homography; only the
// map's own work is timed (votes per frame, then the tiled CRF) and the peak resident memory of
// the whole process is reported (getrusage), with the map's vote tiles' share.
//
//   build/release/bench/semap_bench_groundmap [--laps 3] [--poses FILE] [--out DIR]
// Run from the repository root (SEMAP_SHARED_DATA overrides ../shared/data).

#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "core/label_set.h"
#include "groundmap/ground_map.h"
#include "groundmap/groundmap_sequence.h"
#include "io/kitti.h"

namespace semap {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

double PeakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // kilobytes on Linux
}

// The labelled ground: a 20 cm raster over the trajectory's extent.
struct GroundTruthRaster {
  cv::Mat labels;  // CV_8UC1, row r = z0 + r * cell, column c = x0 + c * cell
  double x0 = 0, z0 = 0, cell = 0.2;

  uint8_t At(double x, double z) const {
    const int c = static_cast<int>((x - x0) / cell), r = static_cast<int>((z - z0) / cell);
    if (c < 0 || r < 0 || c >= labels.cols || r >= labels.rows) return 6;
    return labels.at<uint8_t>(r, c);
  }
};

GroundTruthRaster LayGround(const std::vector<Pose>& poses) {
  GroundTruthRaster g;
  double x1 = -1e9, z1 = -1e9;
  g.x0 = g.z0 = 1e9;
  for (const Pose& p : poses) {
    g.x0 = std::min(g.x0, p.translation().x());
    g.z0 = std::min(g.z0, p.translation().z());
    x1 = std::max(x1, p.translation().x());
    z1 = std::max(z1, p.translation().z());
  }
  g.x0 -= 60;
  g.z0 -= 60;
  const int cols = static_cast<int>((x1 + 60 - g.x0) / g.cell);
  const int rows = static_cast<int>((z1 + 60 - g.z0) / g.cell);
  cv::Mat path(rows, cols, CV_8UC1, cv::Scalar(255));
  std::vector<cv::Point> points;
  for (const Pose& p : poses) {
    points.emplace_back(static_cast<int>((p.translation().x() - g.x0) / g.cell),
                        static_cast<int>((p.translation().z() - g.z0) / g.cell));
  }
  cv::polylines(path, points, false, cv::Scalar(0));
  cv::Mat distance;
  cv::distanceTransform(path, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  g.labels.create(rows, cols, CV_8UC1);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const float d = distance.at<float>(r, c) * static_cast<float>(g.cell);
      g.labels.at<uint8_t>(r, c) = d < 3.5F ? 0 : d < 6.5F ? 4 : 6;
    }
  }
  return g;
}

int Main(int argc, char** argv) {
  const char* env = std::getenv("SEMAP_SHARED_DATA");
  std::filesystem::path poses_path =
      std::filesystem::path(env != nullptr ? env : "../shared/data") / "kitti00-poses" / "00.txt";
  std::filesystem::path out = "out/groundmap_bench";
  int laps = 3;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--laps") laps = std::atoi(argv[i + 1]);
    if (flag == "--poses") poses_path = argv[i + 1];
    if (flag == "--out") out = argv[i + 1];
  }
  const std::vector<Pose> lap = ReadKittiPoses(poses_path);
  const GroundTruthRaster ground = LayGround(lap);

  PinholeCamera camera;  // KITTI 00's left camera
  camera.width = 1241;
  camera.height = 376;
  camera.fx = camera.fy = 718.856;
  camera.cx = 607.1928;
  camera.cy = 185.2157;
  const LabelSet labels = LabelSet::Load("road13");
  GroundMapOptions options;  // defaults: 10 cm cells, 25 x 24 m patch, 512-cell tiles, CRF
  std::filesystem::remove_all(out / "tiles");  // vote tiles of an earlier run
  GroundMap map(labels, options, out / "tiles");

  cv::Mat frame_labels(camera.height, camera.width, CV_8UC1);
  std::uint64_t noise = 88172645463325252ULL;
  double vote_s = 0, render_s = 0, path_m = 0;
  int frames = 0;
  const GroundPlane plane = GroundPlane::Level(1.65);
  for (int l = 0; l < laps; ++l) {
    for (size_t k = 0; k < lap.size(); ++k) {
      const auto t0 = Clock::now();
      const GroundHomography h(camera, lap[k], plane);
      for (int v = 0; v < camera.height; ++v) {
        uint8_t* row = frame_labels.ptr<uint8_t>(v);
        for (int u = 0; u < camera.width; ++u) {
          const std::optional<Eigen::Vector2d> g = h.PixelToGround(u, v);
          row[u] = g ? ground.At(g->x(), g->y()) : 7;  // sky above the horizon
          noise ^= noise << 13;
          noise ^= noise >> 7;
          noise ^= noise << 17;
          if (g && noise % 10 == 0) row[u] = static_cast<uint8_t>((noise >> 8) % 13);
        }
      }
      const auto t1 = Clock::now();
      map.AddFrame(frame_labels, camera, lap[k], plane);
      const auto t2 = Clock::now();
      render_s += Seconds(t0, t1);
      vote_s += Seconds(t1, t2);
      if (k > 0) path_m += (lap[k].translation() - lap[k - 1].translation()).norm();
      ++frames;
      if (frames % 1000 == 0) {
        std::fprintf(stderr, "%d frames, %.1f km, votes %.1f ms/frame, peak RSS %.0f MB\n", frames,
                     path_m / 1000, 1000 * vote_s / frames, PeakRssMb());
      }
    }
  }
  const GroundMapStats during = map.stats();
  const double rss_after_votes = PeakRssMb();
  const auto t3 = Clock::now();
  const GroundMapSolution solution = map.Solve();
  const double solve_s = Seconds(t3, Clock::now());
  const GroundMapStats after = map.stats();

  // Map accuracy per cell against the laid ground (cells whose centre is > 0.2 m from a class
  // boundary of the raster are scored, i.e. not straddling two classes).
  std::int64_t scored = 0, correct_crf = 0, correct_vote = 0;
  for (const auto& [key, tile] : solution.tiles) {
    for (int i = 0; i < options.tile_cells * options.tile_cells; ++i) {
      if (tile.crf[i] == GroundMapSolution::kUnobserved) continue;
      const double x = (key.x * options.tile_cells + i % options.tile_cells + 0.5) * 0.1;
      const double z = (key.z * options.tile_cells + i / options.tile_cells + 0.5) * 0.1;
      const uint8_t truth = ground.At(x, z);
      if (ground.At(x - 0.2, z) != truth || ground.At(x + 0.2, z) != truth ||
          ground.At(x, z - 0.2) != truth || ground.At(x, z + 0.2) != truth) {
        continue;
      }
      ++scored;
      correct_crf += tile.crf[i] == truth;
      correct_vote += tile.unary[i] == truth;
    }
  }
  const std::vector<std::string> files =
      WriteGroundMap(solution, labels, {{"bench", "kitti00 laps"}},
                     GroundMapSequenceOptions{}.max_image_cells, 1024, out);
  const nlohmann::json report = {{"frames", frames},
                                 {"path_km", path_m / 1000},
                                 {"vote_ms_per_frame", 1000 * vote_s / frames},
                                 {"label_generation_ms_per_frame", 1000 * render_s / frames},
                                 {"crf_s", solve_s},
                                 {"crf_ms_per_frame", 1000 * solve_s / frames},
                                 {"tiles", after.tiles},
                                 {"observed_cells", solution.observed_cells},
                                 {"area_km2", solution.observed_cells * 0.01 / 1e6},
                                 {"peak_resident_tiles_while_voting", during.peak_resident_tiles},
                                 {"peak_vote_tiles_mb", after.peak_resident_mb},
                                 {"tiles_written", after.tiles_written},
                                 {"tiles_read", after.tiles_read},
                                 {"peak_rss_mb_after_votes", rss_after_votes},
                                 {"peak_rss_mb", PeakRssMb()},
                                 {"ground_raster_mb", ground.labels.total() / (1024.0 * 1024.0)},
                                 {"energy_before", solution.energy_before},
                                 {"energy_after", solution.energy_after},
                                 {"cell_accuracy_vote_pct", 100.0 * correct_vote / scored},
                                 {"cell_accuracy_crf_pct", 100.0 * correct_crf / scored},
                                 {"outputs", files}};
  std::printf("%s\n", report.dump(2).c_str());
  return 0;
}

}  // namespace
}  // namespace semap

int main(int argc, char** argv) { return semap::Main(argc, argv); }
