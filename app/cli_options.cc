#include "cli_options.h"

#include "core/error.h"

namespace semap::app {

void AddStereoOptions(CLI::App& cmd, StereoOptions& options) {
  static const std::map<std::string, StereoOptions::Mode> kModes = {
      {"sgbm", StereoOptions::Mode::kSgbm},
      {"sgbm3way", StereoOptions::Mode::kSgbm3Way},
      {"hh", StereoOptions::Mode::kHh}};
  cmd.add_option("--num-disparities", options.num_disparities,
                 "disparity search range, a multiple of 16 (pixels)")
      ->capture_default_str();
  cmd.add_option("--block-size", options.block_size, "SGBM block size, odd 1..11")
      ->capture_default_str();
  cmd.add_option("--uniqueness", options.uniqueness_ratio, "uniqueness ratio, percent")
      ->capture_default_str();
  cmd.add_option("--lr-max-diff", options.left_right_max_diff,
                 "left-right check tolerance in pixels (negative: off)")
      ->capture_default_str();
  cmd.add_option("--stereo-mode", options.mode, "sgbm | sgbm3way | hh")
      ->transform(CLI::CheckedTransformer(kModes, CLI::ignore_case))
      ->default_str("sgbm3way");
  cmd.add_option("--max-depth", options.max_depth_m, "largest valid depth, metres")
      ->capture_default_str();
}

void AddOdometryOptions(CLI::App& cmd, OdometryOptions& options) {
  cmd.add_flag("!--no-ba", options.bundle_adjustment,
               "frame-to-frame PnP only, without windowed bundle adjustment");
  cmd.add_option("--window", options.window, "bundle adjustment window, frames")
      ->capture_default_str();
  cmd.add_option("--ba-iterations", options.bundle.max_iterations,
                 "bundle adjustment iterations per frame")
      ->capture_default_str();
}

void AddSynthOptions(CLI::App& cmd, SynthOptions& options) {
  cmd.add_option("--frames", options.frames, "number of stereo frames")->capture_default_str();
  cmd.add_option("--seed", options.seed, "world seed (same seed and options: identical output)")
      ->capture_default_str();
  cmd.add_option("--trajectory", options.trajectory,
                 "KITTI poses file; the street follows this real trajectory")
      ->check(CLI::ExistingFile);
  cmd.add_flag("--moving-vehicles", options.moving_vehicles, "add vehicles driving the other way");
  cmd.add_option("--speed", options.speed_mps, "vehicle speed of a generated path, m/s")
      ->capture_default_str();
  cmd.add_option("--noise", options.sensor_noise_sigma, "sensor noise sigma, grey levels")
      ->capture_default_str();
  cmd.add_flag("--exposure-changes", options.exposure_changes, "vary exposure between frames");
  cmd.add_option("--width", options.width, "image width, pixels")->capture_default_str();
  cmd.add_option("--height", options.height, "image height, pixels")->capture_default_str();
}

void AddFusionOptions(CLI::App& cmd, FusionOptions& options) {
  static const std::map<std::string, MeshMethod> kMethods = {
      {"tetrahedra", MeshMethod::kTetrahedra}, {"cubes", MeshMethod::kCubes}};
  static const std::map<std::string, TsdfOptions::Weighting> kWeightings = {
      {"constant", TsdfOptions::Weighting::kConstant},
      {"inverse-square", TsdfOptions::Weighting::kInverseSquare}};
  cmd.add_option("--voxel", options.tsdf.voxel_m, "TSDF voxel size, metres")->capture_default_str();
  cmd.add_option("--truncation", options.tsdf.truncation_voxels, "truncation distance, voxels")
      ->capture_default_str();
  cmd.add_option("--fusion-max-depth", options.tsdf.max_depth_m,
                 "depths beyond this are not fused, metres")
      ->capture_default_str();
  cmd.add_option("--weighting", options.tsdf.weighting, "constant | inverse-square")
      ->transform(CLI::CheckedTransformer(kWeightings, CLI::ignore_case))
      ->default_str("constant");
  cmd.add_option("--tile", options.tile_m, "side of the rolling grid's tiles, metres")
      ->capture_default_str();
  cmd.add_option("--mesh", options.mesh, "tetrahedra | cubes")
      ->transform(CLI::CheckedTransformer(kMethods, CLI::ignore_case))
      ->default_str("tetrahedra");
  cmd.add_option("--max-jump", options.max_jump_m,
                 "skip frames whose camera jumps farther than this per frame, metres")
      ->capture_default_str();
}

std::pair<int, int> ParseFrameRange(const std::string& text) {
  try {
    const size_t colon = text.find(':');
    if (colon == std::string::npos) {
      const int n = std::stoi(text);
      return {n, n + 1};
    }
    const int first = colon == 0 ? 0 : std::stoi(text.substr(0, colon));
    const int end = colon + 1 == text.size() ? -1 : std::stoi(text.substr(colon + 1));
    return {first, end};
  } catch (const std::exception&) {
    throw Error("--frames '" + text + "': expected A:B, A: or N");
  }
}

}  // namespace semap::app
