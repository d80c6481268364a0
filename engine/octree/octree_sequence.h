#pragma once
// The semantic octree of a whole dataset: stereo point clouds (depth maps at the given poses,
// each point with its pixel's class scores) or LiDAR scans, then the hierarchical CRF, written
// into <out>/octree.ot (occupancy, OctoMap), <out>/octree.sot (Semap's semantic tree) and
// <out>/labelled_voxels.ply, and scored against the synthetic world when the dataset has one.

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <vector>

#include "core/camera.h"
#include "core/pose.h"
#include "core/progress.h"
#include "io/class_scores.h"
#include "io/dataset.h"
#include "io/frame_labels.h"
#include "octree/octree_crf.h"
#include "octree/semantic_octree.h"

namespace semap {

/// Back-projects every `stride`-th pixel with depth in (0, max_depth_m] of `depth` (CV_32FC1)
/// into the world; `labels` (CV_8UC1, may be empty) gives each point's class, `scores` (may be
/// null) its class probabilities. Appends to `points` and to `point_labels`/`point_scores`.
void BackProjectLabelled(const cv::Mat& depth, const cv::Mat& labels, const ClassScores* scores,
                         const PinholeCamera& camera, const Pose& world_from_cam, int stride,
                         double max_depth_m, std::vector<Eigen::Vector3f>& points,
                         std::vector<std::uint8_t>& point_labels, std::vector<float>& point_scores);

/// Inserts one velodyne scan (x, y, z, reflectance in the velodyne frame) placed by
/// world_from_velo; occupancy only.
InsertStats InsertVelodyneScan(SemanticOctree& octree, std::span<const Eigen::Vector4f> scan,
                               const Pose& world_from_velo);

struct OctreeSequenceOptions {
  OctreeOptions octree;
  OctreeCrfOptions crf;
  bool run_crf = true;      ///< runs only when some points carried class scores
  int stride = 4;           ///< every stride-th pixel row and column, >= 1
  double max_depth_m = 30;  ///< depth beyond which stereo pixels are not used, > 0
  /// <depth_dir>/%06d.pfm depth maps of the left camera; nullopt = the dataset's ground truth.
  std::optional<std::filesystem::path> depth_dir;
  /// <scores_dir>/%06d.npz (or .npy) per-pixel class probabilities (io/class_scores.h).
  std::optional<std::filesystem::path> scores_dir;
  /// Label points by the dataset's ground-truth labels (one-hot) when there are no scores.
  bool gt_labels = false;
  /// Or by a frame-label source (io/frame_labels.h: a labels folder, hand labels...): its
  /// scores, else one-hot of its labels; frames it has no labels for insert occupancy only.
  std::optional<FrameLabelSource> labels;
  /// Insert the dataset's velodyne scans (KITTI "Tr" calibration) instead of depth maps.
  bool lidar = false;
  std::vector<int> skip;  ///< frames to leave out
  /// A merge (pipeline/segments.h): instead of inserting the frames, the sum of these trees
  /// (other runs' octree.sot, of the same options; SemanticOctree::Add), then the CRF; the
  /// frames are then read only to score the tree.
  std::vector<std::filesystem::path> merge_trees;
  int first_frame = 0;
  int end_frame = -1;  ///< one past the last; -1 = to the end
  /// Score against the synthetic world's mesh and ground-truth labels (every eval_stride-th
  /// frame) when the dataset has them.
  bool evaluate = true;
  int eval_stride = 5;

  /// Throws semap::Error explaining the first unusable option.
  void Check() const;
  /// The options (not the wiring: depth_dir, scores_dir, labels, skip).
  nlohmann::json ToJson() const { return json::Write(*this); }
  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("octree", self.octree);
    v("crf", self.crf);
    v("run_crf", self.run_crf);
    v("stride", self.stride);
    v("max_depth_m", self.max_depth_m);
    v("gt_labels", self.gt_labels);
    v("lidar", self.lidar);
    v("first_frame", self.first_frame);
    v("end_frame", self.end_frame);
    v("evaluate", self.evaluate);
    v("eval_stride", self.eval_stride);
  }
};

struct OctreeSequenceSummary {
  int frames = 0;
  int skipped = 0;
  std::int64_t points = 0;
  std::int64_t labelled_points = 0;
  double insert_ms_per_frame = 0;
  nlohmann::json tree;        ///< SemanticOctree::Stats after the CRF
  nlohmann::json crf;         ///< OctreeCrfSummary, when it ran
  nlohmann::json evaluation;  ///< occupancy and label accuracy, when the dataset has ground truth
  std::vector<std::string> outputs;
  nlohmann::json ToJson() const;
};

/// `world_from_ref`: one pose of the dataset's reference camera per frame. Throws semap::Error
/// for bad options, a wrong pose count, missing depth/scores/scans or calibration, an unwritable
/// `out_dir`; semap::Cancelled on cancel.
OctreeSequenceSummary BuildOctreeSequence(const Dataset& dataset,
                                          const std::vector<Pose>& world_from_ref,
                                          const OctreeSequenceOptions& options,
                                          const std::filesystem::path& out_dir, Progress& progress);

}  // namespace semap
