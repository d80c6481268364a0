// Memory of TSDF fusion along a long drive: the synthetic street of --world-frames frames is
// built once, then the first --frames frames are rendered on the fly (left camera, ground-truth
// depth, half KITTI resolution) and fused in the rolling grid. Prints JSON: peak resident
// memory (VmHWM) and the resident memory before fusion, tile storage and mesh size per km,
// integration and meshing time. Fusing 500 and 2000 frames of the same world shows whether
// peak memory grows with the length of the drive.
//
//   semap_bench_fusion_memory --frames 500 --world-frames 2000 --voxel 0.1 [--max-depth 20]
//                             --out /tmp/fm

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/progress.h"
#include "fusion/rolling_tsdf.h"
#include "io/project.h"
#include "synth/renderer.h"
#include "synth/sequence.h"

namespace {

namespace fs = std::filesystem;

// A "VmRSS:" style field of /proc/self/status in MiB.
double StatusMib(const std::string& field) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(field + ":", 0) == 0) return std::stod(line.substr(field.size() + 1)) / 1024;
  }
  return 0;
}

double Mib(uintmax_t bytes) { return static_cast<double>(bytes) / (1024 * 1024); }

uintmax_t BytesOf(const fs::path& dir, const std::string& extension) {
  uintmax_t total = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() == extension) total += entry.file_size();
  }
  return total;
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 500, world_frames = 2000;
  double voxel = 0.1, max_depth = 20;  // a longer range than the default: more blocks
  std::string out = "/tmp/semap-fusion-memory";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--frames") frames = std::stoi(value);
    if (flag == "--world-frames") world_frames = std::stoi(value);
    if (flag == "--voxel") voxel = std::stod(value);
    if (flag == "--max-depth") max_depth = std::stod(value);
    if (flag == "--out") out = value;
  }
  semap::SynthOptions options;
  options.frames = std::max(frames, world_frames);
  options.seed = 7;
  options.width = 620;
  options.height = 188;
  options.fx /= 2;
  options.cx /= 2;
  options.cy /= 2;
  const semap::SynthSequence sequence(options);
  const semap::synth::Renderer renderer(sequence.world());
  const semap::PinholeCamera camera = options.Camera();
  semap::FusionOptions fusion_options;
  fusion_options.tsdf.voxel_m = voxel;
  fusion_options.tsdf.max_depth_m = max_depth;
  semap::RollingTsdf fusion(fusion_options, out);
  const double rss_before_mib = StatusMib("VmRSS");
  double integrate_ms = 0, path_m = 0;
  for (int i = 0; i < frames; ++i) {
    const semap::Pose pose = sequence.WorldFromLeft(i);
    if (i > 0) path_m += (pose.translation() - sequence.WorldFromLeft(i - 1).translation()).norm();
    const auto view = renderer.Render(camera, pose, {.time_s = sequence.TimeOf(i)});
    integrate_ms += fusion.Integrate(view.depth, view.color, camera, pose).ms;
  }
  const double hwm_fused_mib = StatusMib("VmHWM");
  const semap::FusionTotals totals = fusion.Finish(semap::NullProgress());
  const double km = path_m / 1000;
  const nlohmann::json result = {
      {"frames", frames},
      {"world_frames", options.frames},
      {"voxel_m", voxel},
      {"max_depth_m", max_depth},
      {"path_m", path_m},
      {"rss_before_fusion_mib", rss_before_mib},
      {"peak_rss_after_integration_mib", hwm_fused_mib},
      {"peak_rss_mib", StatusMib("VmHWM")},
      {"peak_blocks", totals.peak_blocks},
      {"peak_blocks_mib", Mib(totals.peak_blocks * sizeof(semap::VoxelBlock))},
      {"tiles", totals.tiles},
      {"tile_writes", totals.tile_writes},
      {"tile_mib_per_km", Mib(BytesOf(fs::path(out) / semap::project_files::kTiles, ".tsdf")) / km},
      {"mesh_mib_per_km", Mib(fs::file_size(fs::path(out) / semap::project_files::kMesh)) / km},
      {"faces_per_km", totals.faces / km},
      {"integration_ms_per_frame", integrate_ms / frames},
      {"mesh_seconds", totals.mesh_seconds},
      {"mesh_seconds_per_km", totals.mesh_seconds / km}};
  std::printf("%s\n", result.dump(2).c_str());
  return 0;
}
