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
