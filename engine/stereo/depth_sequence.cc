#include "stereo/depth_sequence.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <opencv2/core.hpp>

#include "core/error.h"
#include "eval/depth_metrics.h"
#include "io/atomic_file.h"
#include "io/frame_labels.h"
#include "io/pfm.h"
#include "io/ply.h"
#include "stereo/point_cloud.h"

namespace semap {
namespace fs = std::filesystem;

fs::path DepthMapPath(const fs::path& dir, int frame) { return dir / (FrameStem(frame) + ".pfm"); }

fs::path DepthSigmaPath(const fs::path& dir, int frame) {
  return dir / (FrameStem(frame) + ".sigma.pfm");
}

nlohmann::json DepthSequenceSummary::ToJson() const {
  nlohmann::json j = {{"frames", frames},
                      {"skipped", skipped},
                      {"sgbm_ms_per_frame", std::round(sgbm_ms_per_frame)},
                      {"refine_ms_per_frame", std::round(refine_ms_per_frame)},
                      {"valid_pct", std::round(valid_pct * 10) / 10}};
  if (!accuracy.is_null()) j["accuracy"] = accuracy;
  return j;
}

DepthSequenceSummary ComputeDepthSequence(const Dataset& dataset,
                                          const DepthSequenceOptions& options,
                                          const fs::path& out_dir, Progress& progress) {
  options.stereo.Check();
  const int end = options.end_frame < 0 ? dataset.size() : options.end_frame;
  if (options.first_frame < 0 || end > dataset.size() || options.first_frame >= end) {
    throw Error("frame range " + std::to_string(options.first_frame) + ":" + std::to_string(end) +
                " is outside the dataset's 0:" + std::to_string(dataset.size()));
  }
  EnsureWritableDir(out_dir);
  const StereoRig& rig = dataset.rig();
  DepthEvaluator evaluator({0, 10, 20, 40, 80}, rig.baseline_m * rig.left.fx);
  DepthSequenceSummary summary;
  double sgbm_seconds = 0, refine_seconds = 0;
  int64_t valid = 0, pixels = 0;
  const bool evaluate = dataset.has_gt_depth();
  progress.BeginStage("depth", end - options.first_frame);
  for (int i = options.first_frame; i < end; ++i) {
    const bool listed =
        std::find(options.skip.begin(), options.skip.end(), i) != options.skip.end();
    if (listed || !dataset.frames()[i].right) {
      ++summary.skipped;
      progress.Advance();
      continue;
    }
    const Frame frame =
        dataset.LoadFrame(i, {.left = true, .right = true, .ground_truth = evaluate});
    const auto start = std::chrono::steady_clock::now();
    const cv::Mat sgbm = ComputeSgbm(frame.left, frame.right, options.stereo);
    const auto matched = std::chrono::steady_clock::now();
    const RefinedDisparity stereo =
        RefineDisparity(frame.left, sgbm, options.stereo.block_size, options.stereo.refine);
    sgbm_seconds += std::chrono::duration<double>(matched - start).count();
    refine_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - matched).count();
    const cv::Mat depth = DepthFromDisparity(stereo.disparity, rig, options.stereo);
    const fs::path path = DepthMapPath(out_dir, i);
    WritePfm(path, depth);
    summary.outputs.push_back(path.filename().string());
    if (options.write_sigma) {
      const fs::path sigma = DepthSigmaPath(out_dir, i);
      WritePfm(sigma, DepthSigma(depth, stereo.confidence, rig, options.stereo.refine));
      summary.outputs.push_back(sigma.filename().string());
    }
    valid += cv::countNonZero(depth);
    pixels += depth.total();
    if (evaluate && !frame.gt_depth.empty()) evaluator.Add(depth, frame.gt_depth);
    if (options.write_clouds) {
      const Pose world_from_left = frame.world_from_cam
                                       ? *frame.world_from_cam * rig.reference_from_left
                                       : rig.reference_from_left;
      char name[32];
      std::snprintf(name, sizeof(name), "clouds/%06d.ply", i);
      WritePly(out_dir / name, DepthToPointCloud(depth, frame.left, rig.left, world_from_left,
                                                 options.cloud_stride));
      summary.outputs.push_back(name);
    }
    ++summary.frames;
    progress.Advance();
  }
  progress.EndStage();
  summary.sgbm_ms_per_frame = summary.frames > 0 ? 1000 * sgbm_seconds / summary.frames : 0;
  summary.refine_ms_per_frame = summary.frames > 0 ? 1000 * refine_seconds / summary.frames : 0;
  summary.valid_pct = pixels > 0 ? 100.0 * valid / pixels : 0;
  if (evaluate) {
    nlohmann::json bands = nlohmann::json::array();
    for (const auto& b : evaluator.Bands()) bands.push_back(b.ToJson());
    const DepthBandMetrics all = evaluator.Overall();
    summary.accuracy = {{"bands", bands},
                        {"median_rel_error_pct", all.median_rel_error_pct},
                        {"bad_2px_pct", all.bad_pct},
                        {"density_pct", all.density_pct}};
  }
  return summary;
}

}  // namespace semap
