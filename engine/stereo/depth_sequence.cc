#include "stereo/depth_sequence.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <opencv2/core.hpp>

#include "core/error.h"
#include "eval/depth_metrics.h"
#include "io/atomic_file.h"
#include "io/frame_labels.h"
#include "io/pfm.h"
#include "io/ply.h"
#include "stereo/point_cloud.h"
#include "stereo/refine.h"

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
                      {"consistency_ms_per_frame", std::round(consistency_ms_per_frame)},
                      {"consistency_dropped_pct", std::round(consistency_dropped_pct * 10) / 10},
                      {"valid_pct", std::round(valid_pct * 10) / 10}};
  if (!accuracy.is_null()) j["accuracy"] = accuracy;
  return j;
}

namespace {

// A frame's depth before the multi-view test, kept while it is a neighbour of a frame to come.
struct RawDepth {
  int index = 0;
  Frame frame;  ///< left image (clouds) and ground-truth depth (evaluation)
  PosedDepth view;
};

// The sequence's evaluation: error by ground-truth depth band.
DepthEvaluator SequenceEvaluator(const StereoRig& rig) {
  return DepthEvaluator({0, 10, 20, 40, 80}, rig.baseline_m * rig.left.fx);
}

nlohmann::json AccuracyJson(const DepthEvaluator& evaluator) {
  nlohmann::json bands = nlohmann::json::array();
  for (const auto& b : evaluator.Bands()) bands.push_back(b.ToJson());
  const DepthBandMetrics all = evaluator.Overall();
  return {{"bands", bands},
          {"median_rel_error_pct", all.median_rel_error_pct},
          {"bad_2px_pct", all.bad_pct},
          {"density_pct", all.density_pct}};
}

}  // namespace

DepthSequenceSummary ComputeDepthSequence(const Dataset& dataset,
                                          const DepthSequenceOptions& options,
                                          const fs::path& out_dir, Progress& progress) {
  options.stereo.Check();
  options.consistency.Check();
  const int end = options.end_frame < 0 ? dataset.size() : options.end_frame;
  const std::string range = std::to_string(options.first_frame) + ":" + std::to_string(end);
  if (options.first_frame >= end) throw Error("frame range " + range + " is empty");
  if (options.first_frame < 0 || end > dataset.size()) {
    throw Error("frame range " + range +
                " is outside the dataset's 0:" + std::to_string(dataset.size()));
  }
  const int k = options.consistency.neighbours;
  if (k > 0 && static_cast<int>(options.world_from_ref.size()) < end) {
    throw Error("depth consistency needs a pose for every frame up to " + std::to_string(end) +
                ", got " + std::to_string(options.world_from_ref.size()));
  }
  EnsureWritableDir(out_dir);
  const StereoRig& rig = dataset.rig();
  DepthEvaluator evaluator = SequenceEvaluator(rig);
  DepthSequenceSummary summary;
  double sgbm_seconds = 0, refine_seconds = 0, consistency_seconds = 0;
  int64_t valid = 0, pixels = 0, tested = 0, dropped = 0;
  const bool evaluate = dataset.has_gt_depth();

  // Writes frame `raw.index`, tested against the kept frames within k of it.
  auto finish = [&](const RawDepth& raw, const std::deque<RawDepth>& window) {
    cv::Mat depth = raw.view.depth, sigma = raw.view.sigma;
    if (k > 0) {
      std::vector<PosedDepth> neighbours;  // of its own drive (an area has several)
      const std::pair<int, int> drive = dataset.DriveRange(raw.index);
      for (const RawDepth& other : window) {
        if (other.index != raw.index && std::abs(other.index - raw.index) <= k &&
            other.index >= drive.first && other.index < drive.second) {
          neighbours.push_back(other.view);
        }
      }
      const auto start = std::chrono::steady_clock::now();
      ConsistentDepth consistent =
          MakeDepthConsistent(raw.view, neighbours, rig.left, options.consistency);
      consistency_seconds +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      depth = consistent.depth;
      sigma = consistent.sigma;
      tested += consistent.tested;
      dropped += consistent.dropped;
    }
    const fs::path path = DepthMapPath(out_dir, raw.index);
    WritePfm(path, depth);
    summary.outputs.push_back(path.filename().string());
    if (options.write_sigma) {
      const fs::path sigma_path = DepthSigmaPath(out_dir, raw.index);
      WritePfm(sigma_path, sigma);
      summary.outputs.push_back(sigma_path.filename().string());
    }
    valid += cv::countNonZero(depth);
    pixels += depth.total();
    if (evaluate && !raw.frame.gt_depth.empty()) evaluator.Add(depth, raw.frame.gt_depth);
    if (options.write_clouds) {
      const Pose world_from_left = raw.frame.world_from_cam
                                       ? *raw.frame.world_from_cam * rig.reference_from_left
                                       : rig.reference_from_left;
      char name[32];
      std::snprintf(name, sizeof(name), "clouds/%06d.ply", raw.index);
      WritePly(out_dir / name, DepthToPointCloud(depth, raw.frame.left, rig.left, world_from_left,
                                                 options.cloud_stride));
      summary.outputs.push_back(name);
    }
    ++summary.frames;
  };

  // Frames are computed in order; frame i is finished once frame i + k has been computed (or
  // the range ends), and dropped from the window once no frame to come is within k of it.
  std::deque<RawDepth> window;
  std::size_t next_to_finish = 0;  // position in `window`
  auto finish_ready = [&](int computed_up_to) {
    while (next_to_finish < window.size() && window[next_to_finish].index + k <= computed_up_to) {
      finish(window[next_to_finish], window);
      ++next_to_finish;
      const int next_index =
          next_to_finish < window.size() ? window[next_to_finish].index : computed_up_to + 1;
      while (!window.empty() && window.front().index + k < next_index) {
        window.pop_front();
        --next_to_finish;
      }
    }
  };
  progress.BeginStage("depth", end - options.first_frame);
  for (int i = options.first_frame; i < end; ++i) {
    const bool listed =
        std::find(options.skip.begin(), options.skip.end(), i) != options.skip.end();
    if (listed || !dataset.frames()[i].right) {
      ++summary.skipped;
    } else {
      RawDepth raw{
          .index = i,
          .frame = dataset.LoadFrame(i, {.left = true, .right = true, .ground_truth = evaluate})};
      const auto start = std::chrono::steady_clock::now();
      const cv::Mat sgbm = ComputeSgbm(raw.frame.left, raw.frame.right, options.stereo);
      const auto matched = std::chrono::steady_clock::now();
      const RefinedDisparity stereo =
          RefineDisparity(raw.frame.left, sgbm, options.stereo.block_size, options.stereo.refine);
      sgbm_seconds += std::chrono::duration<double>(matched - start).count();
      refine_seconds +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - matched).count();
      raw.frame.right.release();
      raw.view.depth = DepthFromDisparity(stereo.disparity, rig, options.stereo);
      raw.view.sigma = DepthSigma(raw.view.depth, stereo.confidence, rig, options.stereo.refine);
      if (k > 0) raw.view.world_from_cam = options.world_from_ref[i] * rig.reference_from_left;
      window.push_back(std::move(raw));
    }
    finish_ready(i);
    progress.Advance();
  }
  finish_ready(end - 1 + k);
  progress.EndStage();
  summary.sgbm_ms_per_frame = summary.frames > 0 ? 1000 * sgbm_seconds / summary.frames : 0;
  summary.refine_ms_per_frame = summary.frames > 0 ? 1000 * refine_seconds / summary.frames : 0;
  summary.consistency_ms_per_frame =
      summary.frames > 0 ? 1000 * consistency_seconds / summary.frames : 0;
  summary.consistency_dropped_pct = tested > 0 ? 100.0 * dropped / tested : 0;
  summary.valid_pct = pixels > 0 ? 100.0 * valid / pixels : 0;
  if (evaluate) summary.accuracy = AccuracyJson(evaluator);
  return summary;
}

nlohmann::json EvaluateDepthMaps(const Dataset& dataset, const fs::path& dir,
                                 const std::vector<int>& frames, Progress& progress) {
  if (!dataset.has_gt_depth()) return nullptr;
  DepthEvaluator evaluator = SequenceEvaluator(dataset.rig());
  progress.BeginStage("depth eval", static_cast<std::int64_t>(frames.size()));
  for (int k : frames) {
    const cv::Mat truth =
        dataset.LoadFrame(k, {.left = false, .right = false, .ground_truth = true}).gt_depth;
    if (!truth.empty()) evaluator.Add(ReadPfm(DepthMapPath(dir, k)), truth);
    progress.Advance();
  }
  progress.EndStage();
  return AccuracyJson(evaluator);
}

}  // namespace semap
