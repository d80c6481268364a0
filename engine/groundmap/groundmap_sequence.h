#pragma once
// The ground map of a whole dataset: per frame a ground plane (given camera height, or a RANSAC
// fit to the road points of stereo or ground-truth depth), the votes of its labelled pixels,
// then the map CRF; written into <out>/ (docs/file-formats.md, "Ground map") and, when the
// dataset has ground-truth labels, scored by back-projecting the map into the images and, for a
// synthetic world, from above against the world's own labels (groundmap/top_down.h).

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/label_set.h"
#include "core/progress.h"
#include "groundmap/ground_map.h"
#include "groundmap/ground_plane.h"
#include "groundmap/groundmap_file.h"
#include "io/dataset.h"
#include "io/frame_labels.h"

namespace semap {

struct GroundMapSequenceOptions {
  GroundMapOptions map;
  /// Frame labels (their index images): a labels folder or the dataset's ground truth.
  FrameLabelSource labels{.ground_truth = true};
  /// Label set of the labels; empty = the dataset's ground-truth set, else road13.
  std::string label_set;
  /// kGiven: a level camera camera_height_m above the ground. kStereo: RANSAC plane through the
  /// depth_dir maps' points of plane_classes pixels (labels of the label source). kGroundTruth:
  /// the same through the dataset's ground-truth depth and labels. A rejected fit falls back to
  /// the given height (counted in the summary).
  enum class Height { kGiven, kStereo, kGroundTruth };
  Height height = Height::kGiven;
  double camera_height_m = 1.65;
  std::optional<std::filesystem::path> depth_dir;  ///< <depth_dir>/%06d.pfm for kStereo
  PlaneFitOptions plane_fit;
  std::vector<std::string> plane_classes = {"road"};
  std::vector<int> skip;  ///< frames to leave out
  /// A merge (pipeline/segments.h): instead of the frames' votes, the sum of these vote folders'
  /// (other runs' <out>/tiles, of the same options); the frames are then read only to score the
  /// map (planes of the scored frames, ground truth).
  std::vector<std::filesystem::path> merge_votes;
  int first_frame = 0;
  int end_frame = -1;  ///< one past the last; -1 = to the end
  /// Back-projection scoring, every eval_stride-th mapped frame, over the scored pixels: those
  /// whose ground truth is one of ground_classes and whose plane point lies in the frame's patch.
  bool evaluate = true;
  int eval_stride = 5;
  std::vector<std::string> ground_classes = {"road", "pavement", "misc-vegetation"};
  /// Full-resolution images only up to this many cells (the overview is always written).
  std::int64_t max_image_cells = 100'000'000;
  int overview_max_side = 1024;  ///< overview.png's longer side at most this, pixels

  static constexpr json::Names kHeightNames{std::to_array<json::Named<Height>>(
      {{Height::kGiven, "given"}, {Height::kStereo, "stereo"}, {Height::kGroundTruth, "gt"}})};

  /// Throws semap::Error explaining the first unusable option.
  void Check() const;
  /// The options (not the wiring: labels, depth_dir, skip).
  nlohmann::json ToJson() const { return json::Write(*this); }
  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("map", self.map);
    v("label_set", self.label_set);
    v("height", self.height, kHeightNames);
    v("camera_height_m", self.camera_height_m);
    v("plane_fit", self.plane_fit);
    v("plane_classes", self.plane_classes);
    v("first_frame", self.first_frame);
    v("end_frame", self.end_frame);
    v("evaluate", self.evaluate);
    v("eval_stride", self.eval_stride);
    v("ground_classes", self.ground_classes);
    v("max_image_cells", self.max_image_cells);
    v("overview_max_side", self.overview_max_side);
  }
};

struct GroundMapSequenceSummary {
  int frames = 0;
  int skipped = 0;
  int plane_fits = 0;       ///< frames whose plane came from a fit
  int plane_fallbacks = 0;  ///< fits rejected: the given height was used
  double mean_height_m = 0;
  double vote_ms_per_frame = 0;   ///< GroundMap::AddFrame alone
  double plane_ms_per_frame = 0;  ///< reading the depth and the RANSAC fit
  double crf_seconds = 0;
  double energy_before = 0;
  double energy_after = 0;
  std::int64_t observed_cells = 0;
  double path_length_m = 0;
  GroundMapStats stats;
  /// {"before_crf", "after_crf"}: ConfusionMatrix JSON, when scored by back-projection
  /// (evaluation.json also holds "top_down").
  nlohmann::json evaluation;
  /// The map judged from above (groundmap/top_down.h EvaluateTopDown), for a synthetic world.
  nlohmann::json top_down;
  std::vector<std::string> outputs;  ///< relative to the output folder
  nlohmann::json ToJson() const;
};

/// Writes <out>/tiles/ (the votes, GroundMap::WriteTiles) beside the files of groundmap_file.h.
/// `world_from_ref`: one pose of the dataset's reference camera per frame. Throws semap::Error
/// for bad options, a wrong pose count, non-finite poses, missing labels or depth, a label image
/// of the wrong size, an unwritable `out_dir`; semap::Cancelled on cancel.
GroundMapSequenceSummary BuildGroundMapSequence(const Dataset& dataset,
                                                const std::vector<Pose>& world_from_ref,
                                                const GroundMapSequenceOptions& options,
                                                const std::filesystem::path& out_dir,
                                                Progress& progress);

}  // namespace semap
