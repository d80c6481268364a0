#pragma once
// TSDF fusion of a dataset's depth maps (a folder of PFMs, e.g. the depth stage's, or the
// dataset's ground-truth depth) at given poses, into <out>/mesh.ply and <out>/tiles/, scored
// against the synthetic world's mesh when the dataset has one.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "core/progress.h"
#include "fusion/rolling_tsdf.h"
#include "io/dataset.h"

namespace semap {

struct FusionSequenceOptions {
  FusionOptions fusion;
  int first_frame = 0;
  int end_frame = -1;  ///< one past the last; -1 = to the end
  /// <depth_dir>/%06d.pfm, depth of the left camera in metres; nullopt = the dataset's
  /// ground-truth depth.
  std::optional<std::filesystem::path> depth_dir;
  std::vector<int> skip;  ///< frames to leave out (e.g. found unreadable)
  /// A merge (pipeline/segments.h): instead of fusing the frames, the sum of these tile folders
  /// (other runs' <out>/tiles, of the same options), meshed; the frames are then read only to
  /// score the mesh.
  std::vector<std::filesystem::path> merge_tiles;
  /// Score the mesh against the dataset's world mesh when it has one (and ground-truth depth
  /// for the visible surface): accuracy and completeness within 1.5 voxels.
  bool evaluate = true;
};

struct FusionSequenceSummary {
  int frames = 0;   ///< frames fused
  int skipped = 0;  ///< frames without depth, with a bad pose or listed in skip
  nlohmann::json warnings = nlohmann::json::array();  ///< {frame, problem}
  FusionTotals totals;
  double integration_ms_per_frame = 0;  ///< mean, including tile roll-out/in
  nlohmann::json accuracy;  ///< MeshAccuracy, with its bands (empty without a world mesh)
  nlohmann::json ToJson() const;
};

/// `world_from_ref`: one pose of the dataset's reference camera per dataset frame. Throws
/// semap::Error for bad options, a pose count other than the frame count, an unreadable or
/// mis-sized depth map (naming the file), an unwritable `out_dir`; semap::Cancelled on cancel.
/// Frames with a bad pose or no valid depth are skipped with a warning.
FusionSequenceSummary FuseSequence(const Dataset& dataset, const std::vector<Pose>& world_from_ref,
                                   const FusionSequenceOptions& options,
                                   const std::filesystem::path& out_dir, Progress& progress);

}  // namespace semap
