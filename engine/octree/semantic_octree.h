#pragma once
// The semantic octree (METHODS.md section 8): an OctoMap occupancy tree (16 levels, 8 cm leaves
// by default, log-odds with OctoMap's clamping) whose leaves also accumulate the class scores of
// the points that end in them. Point clouds are inserted by OctoMap's own ray casting (free
// along each ray, occupied at its end, rays beyond the maximum range free up to it and leave no
// endpoint). Answers free / occupied-by-class / unknown for a point or a box.
//
// Class scores are kept compactly: one uint16 per class holding the accumulated probability
// x 255 (all counts of a leaf are halved when one would overflow, which keeps their ratios), in
// a pool indexed from the node, so free space costs no more than in a plain OcTree.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "core/progress.h"
#include "io/json_fields.h"

namespace semap {

namespace octree_detail {
class SemanticTree;
}

struct OctreeOptions {
  /// Leaf side, metres, (0, 10]. OctoMap fixes the depth at 16 levels, so the tree spans
  /// 2^16 leaves per axis (5.2 km at 8 cm).
  double resolution_m = 0.08;
  /// Rays longer than this only free space up to it and mark no endpoint; <= 0: unlimited.
  double max_range_m = 50;
  /// OctoMap's sensor model and clamping, as probabilities in (0, 1).
  double prob_hit = 0.7;
  double prob_miss = 0.4;
  double clamp_min = 0.1192;
  double clamp_max = 0.971;
  double occupied_threshold = 0.5;  ///< a leaf above this is occupied, at or below free
  /// Merge the points of a cloud falling into the same leaf before ray casting (OctoMap's
  /// "discretize": much faster for dense clouds, same endpoints).
  bool discretize = true;

  /// Throws semap::Error explaining the first unusable option.
  void Check() const;
  nlohmann::json ToJson() const { return json::Write(*this); }
  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("resolution_m", self.resolution_m);
    v("max_range_m", self.max_range_m);
    v("prob_hit", self.prob_hit);
    v("prob_miss", self.prob_miss);
    v("clamp_min", self.clamp_min);
    v("clamp_max", self.clamp_max);
    v("occupied_threshold", self.occupied_threshold);
    v("discretize", self.discretize);
  }
};

enum class SpaceState { kUnknown, kFree, kOccupied };
const char* SpaceStateName(SpaceState state);

struct PointQuery {
  SpaceState state = SpaceState::kUnknown;
  int label = -1;          ///< class of an occupied leaf; -1 when unlabelled (or not occupied)
  double occupancy = 0.5;  ///< probability; 0.5 when unknown
  double leaf_size_m = 0;  ///< side of the leaf answering (larger for pruned free space)
};

/// Volumes of an axis-aligned box, m^3; unknown = box volume - free - occupied.
struct BoxQuery {
  double volume_m3 = 0;
  double free_m3 = 0;
  double occupied_m3 = 0;
  double unknown_m3 = 0;
  std::vector<double> occupied_by_class_m3;  ///< per class; unlabelled occupied space in none
};

/// One leaf of the tree, for enumeration.
struct OctreeLeaf {
  Eigen::Vector3d centre;
  double size_m = 0;
  float log_odds = 0;
  bool occupied = false;
  bool max_depth = true;  ///< a leaf at the finest level (not pruned space)
  int label = -1;         ///< see PointQuery::label
  /// Accumulated probability x 255 per class; empty when no labelled point fell in the leaf.
  std::span<const std::uint16_t> scores;
};

struct InsertStats {
  std::int64_t points = 0;
  std::int64_t labelled_points = 0;  ///< points with scores whose endpoint was inserted
  double ms = 0;
};

class SemanticOctree {
 public:
  /// `num_classes` in [1, 256]; `label_set` names the classes (e.g. "road13"). Throws
  /// semap::Error on bad options.
  SemanticOctree(OctreeOptions options, int num_classes, std::string label_set);
  ~SemanticOctree();
  SemanticOctree(SemanticOctree&&) noexcept;
  SemanticOctree& operator=(SemanticOctree&&) noexcept;

  const OctreeOptions& options() const { return options_; }
  int num_classes() const { return num_classes_; }
  const std::string& label_set() const { return label_set_; }

  /// Inserts points (world frame) seen from `origin`. `scores` is empty (occupancy only) or
  /// holds points.size() * num_classes() probabilities, point-major. Leaves inner nodes stale
  /// until UpdateInner() (queries and writers call it themselves). Clears CRF labels.
  InsertStats Insert(const Eigen::Vector3d& origin, std::span<const Eigen::Vector3f> points,
                     std::span<const float> scores = {});
  /// As Insert with one class id per point (probability 1); ids >= num_classes() (e.g. void 255)
  /// add occupancy only.
  InsertStats InsertLabelled(const Eigen::Vector3d& origin, std::span<const Eigen::Vector3f> points,
                             std::span<const std::uint8_t> labels);
  /// Adds another tree's evidence (of the same options and classes): each leaf's log-odds added
  /// to this tree's over the same space (clamped as OctoMap clamps), its class counts added
  /// (halved first where one would overflow, as insertion does). Trees of disjoint sets of frames
  /// add up to the tree of all of them, exactly but for where a leaf's sum reaches a clamping
  /// bound or a count overflows. Clears CRF labels. Throws semap::Error for other options.
  void Add(const SemanticOctree& other);
  /// Brings inner nodes' occupancy up to date (OctoMap's updateInnerOccupancy).
  void UpdateInner();
  /// Merges 8 equal unlabelled siblings into their parent (OctoMap's prune).
  void Prune();

  PointQuery Query(const Eigen::Vector3d& point) const;
  /// Throws semap::Error when max is not above min on every axis.
  BoxQuery QueryBox(const Eigen::Vector3d& min, const Eigen::Vector3d& max) const;

  /// Visits every leaf (known space); stop by returning false.
  void ForEachLeaf(const std::function<bool(const OctreeLeaf&)>& visit) const;

  /// True once SetCrfLabels ran (labels are then the CRF's, not the argmax of the scores).
  bool has_crf_labels() const { return crf_labels_; }

  std::size_t num_nodes() const;
  std::size_t num_leaves() const;
  /// Bytes of the tree (OctoMap's memoryUsage()) plus the score pool.
  std::size_t MemoryBytes() const;
  nlohmann::json Stats() const;

  /// The occupancy alone as an OctoMap OcTree file (.ot), readable by octovis and OctoMap's
  /// tools. Written atomically; throws semap::Error naming the file on failure.
  void WriteOt(const std::filesystem::path& path) const;
  /// Semap's own versioned binary format with the scores and labels (docs/file-formats.md).
  void Write(const std::filesystem::path& path) const;
  /// Throws semap::Error naming the file when it is missing, not a Semap octree, of another
  /// version, truncated or inconsistent; reports stage "read octree" in nodes and throws
  /// semap::Cancelled when `progress` is cancelled.
  static SemanticOctree Read(const std::filesystem::path& path,
                             Progress& progress = NullProgress());
  /// Centres of the occupied leaves with a label, coloured by `colors` (one RGB per class) and
  /// carrying the label, as a binary PLY point cloud.
  void WriteLabelledPly(const std::filesystem::path& path,
                        std::span<const std::array<std::uint8_t, 3>> colors) const;

  /// The OctoMap tree, for engine/octree's own algorithms (octree_internal.h).
  octree_detail::SemanticTree& tree() { return *tree_; }
  const octree_detail::SemanticTree& tree() const { return *tree_; }
  /// Marks CRF labels as set / cleared (octree_crf.cc stores them in the leaves).
  void set_crf_labels(bool value) { crf_labels_ = value; }

 private:
  void EnsureInner() const;

  OctreeOptions options_;
  int num_classes_;
  std::string label_set_;
  std::unique_ptr<octree_detail::SemanticTree> tree_;
  mutable bool inner_dirty_ = false;
  bool crf_labels_ = false;
};

}  // namespace semap
