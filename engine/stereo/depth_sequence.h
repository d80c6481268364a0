#pragma once
// Depth maps for a range of frames of a dataset, written as PFM (metres, lossless), optionally
// with PLY point clouds, and evaluated against ground-truth depth when the dataset has it.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/pose.h"
#include "core/progress.h"
#include "io/dataset.h"
#include "stereo/consistency.h"
#include "stereo/disparity.h"

namespace semap {

struct DepthSequenceOptions {
  StereoOptions stereo;
  /// Multi-view test of each depth map against its neighbours' (stereo/consistency.h); needs
  /// world_from_ref.
  DepthConsistencyOptions consistency;
  /// Pose of each frame's reference camera (dataset convention), indexed by frame; needed only
  /// for the consistency test.
  std::vector<Pose> world_from_ref;
  int first_frame = 0;
  int end_frame = -1;         ///< one past the last frame; -1 = to the end
  std::vector<int> skip;      ///< frames to leave out (e.g. found unreadable)
  bool write_clouds = false;  ///< also write <out>/clouds/%06d.ply in the world frame
  bool write_sigma = true;    ///< also write <out>/%06d.sigma.pfm (DepthSigma, metres)
  int cloud_stride = 2;       ///< every n-th pixel row and column in the clouds
};

struct DepthSequenceSummary {
  int frames = 0;   ///< frames with a depth map
  int skipped = 0;  ///< frames without a right image or listed in skip
  double sgbm_ms_per_frame = 0;
  double refine_ms_per_frame = 0;       ///< confidence, thresholding, filling, sigma not included
  double consistency_ms_per_frame = 0;  ///< the multi-view test
  double consistency_dropped_pct = 0;   ///< of the depths a neighbour tested, those dropped
  double valid_pct = 0;                 ///< pixels with a valid depth
  nlohmann::json accuracy;              ///< per-band errors against ground truth (empty when none)
  std::vector<std::string> outputs;     ///< written files, relative to the output folder
  nlohmann::json ToJson() const;
};

/// Computes and writes <out>/%06d.pfm for each frame. Throws semap::Error for bad options or
/// unreadable frames, semap::Cancelled on cancel (files written so far stay complete).
DepthSequenceSummary ComputeDepthSequence(const Dataset& dataset,
                                          const DepthSequenceOptions& options,
                                          const std::filesystem::path& out_dir, Progress& progress);

/// The accuracy ComputeDepthSequence reports (DepthSequenceSummary::accuracy) of the depth maps
/// <dir>/%06d.pfm of `frames` against the dataset's ground-truth depth; null when the dataset
/// has none. Throws semap::Error naming an unreadable map.
nlohmann::json EvaluateDepthMaps(const Dataset& dataset, const std::filesystem::path& dir,
                                 const std::vector<int>& frames, Progress& progress);

/// <dir>/%06d.pfm
std::filesystem::path DepthMapPath(const std::filesystem::path& dir, int frame);
/// <dir>/%06d.sigma.pfm: the depth's standard deviation per pixel (stereo/refine.h).
std::filesystem::path DepthSigmaPath(const std::filesystem::path& dir, int frame);

}  // namespace semap
