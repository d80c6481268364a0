#include "octree/semantic_octree.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/error.h"
#include "octree/octree_internal.h"

namespace semap {

using octree_detail::kFreeLabel;
using octree_detail::kNoLabel;
using octree_detail::SemanticNode;
using octree_detail::SemanticTree;

void OctreeOptions::Check() const {
  auto probability = [](double p, const char* name) {
    if (!(p > 0 && p < 1)) {
      throw Error(std::string("octree option ") + name + " = " + std::to_string(p) +
                  ": must be a probability in (0, 1)");
    }
  };
  if (!(resolution_m > 0 && resolution_m <= 10)) {
    throw Error("octree resolution " + std::to_string(resolution_m) + " m: must be in (0, 10]");
  }
  if (!std::isfinite(max_range_m)) throw Error("octree max_range_m must be finite");
  probability(prob_hit, "prob_hit");
  probability(prob_miss, "prob_miss");
  probability(clamp_min, "clamp_min");
  probability(clamp_max, "clamp_max");
  probability(occupied_threshold, "occupied_threshold");
  if (prob_hit <= 0.5 || prob_miss >= 0.5) {
    throw Error("octree sensor model: prob_hit must exceed 0.5 and prob_miss be below it");
  }
  if (clamp_min >= occupied_threshold || clamp_max <= occupied_threshold) {
    throw Error("octree clamping: clamp_min < occupied_threshold < clamp_max is required");
  }
}

const char* SpaceStateName(SpaceState state) {
  switch (state) {
    case SpaceState::kFree:
      return "free";
    case SpaceState::kOccupied:
      return "occupied";
    case SpaceState::kUnknown:
      break;
  }
  return "unknown";
}

namespace {

/// The label of a leaf: the CRF's when it ran, else the argmax of the accumulated scores.
int LeafLabel(const SemanticTree& tree, const SemanticNode& node, bool crf) {
  if (node.block == 0) return -1;
  const auto block = tree.Block(node);
  if (crf) {
    const std::uint16_t label = block[tree.num_classes()];
    return label == kNoLabel || label == kFreeLabel ? -1 : label;
  }
  const auto counts = block.first(tree.num_classes());
  const auto best = std::max_element(counts.begin(), counts.end());
  return *best == 0 ? -1 : static_cast<int>(best - counts.begin());
}

bool CrfFree(const SemanticTree& tree, const SemanticNode& node, bool crf) {
  return crf && node.block != 0 && tree.Block(node)[tree.num_classes()] == kFreeLabel;
}

/// Adds probabilities x 255 to a leaf's counts; halves them all first when one would overflow.
template <typename Quantised>
void Accumulate(std::span<std::uint16_t> counts, Quantised&& quantised) {
  const int n = static_cast<int>(counts.size());
  bool overflow = false;
  for (int l = 0; l < n; ++l) overflow |= counts[l] + quantised(l) > 0xFFFF;
  if (overflow) {
    for (auto& c : counts) c = static_cast<std::uint16_t>(c / 2);
  }
  for (int l = 0; l < n; ++l) {
    counts[l] = static_cast<std::uint16_t>(std::min(0xFFFF, counts[l] + quantised(l)));
  }
}

/// OctoMap's own insertPointCloud (computeUpdate then lazy updateNode), then `add_scores(i,
/// counts)` for every point i whose endpoint was inserted.
template <typename AddScores>
InsertStats InsertCore(SemanticTree& tree, const OctreeOptions& options,
                       const Eigen::Vector3d& origin, std::span<const Eigen::Vector3f> points,
                       bool labelled, AddScores&& add_scores) {
  const auto start = std::chrono::steady_clock::now();
  InsertStats stats;
  stats.points = static_cast<std::int64_t>(points.size());
  octomap::Pointcloud cloud;
  cloud.reserve(points.size());
  for (const Eigen::Vector3f& p : points) {
    if (p.allFinite()) cloud.push_back(p.x(), p.y(), p.z());
  }
  const octomap::point3d sensor(static_cast<float>(origin.x()), static_cast<float>(origin.y()),
                                static_cast<float>(origin.z()));
  const double max_range = options.max_range_m > 0 ? options.max_range_m : -1.0;
  octomap::KeySet free_cells, occupied_cells;
  if (options.discretize) {
    tree.computeDiscreteUpdate(cloud, sensor, free_cells, occupied_cells, max_range);
  } else {
    tree.computeUpdate(cloud, sensor, free_cells, occupied_cells, max_range);
  }
  for (const octomap::OcTreeKey& key : free_cells) tree.updateNode(key, false, true);
  for (const octomap::OcTreeKey& key : occupied_cells) tree.updateNode(key, true, true);
  if (labelled) {
    const float range2 = static_cast<float>(max_range * max_range);
    const Eigen::Vector3f o = origin.cast<float>();
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3f& p = points[i];
      if (!p.allFinite() || (max_range > 0 && (p - o).squaredNorm() > range2)) continue;
      octomap::OcTreeKey key;
      if (!tree.coordToKeyChecked(octomap::point3d(p.x(), p.y(), p.z()), key)) continue;
      if (add_scores(
              i, [&]() { return tree.EnsureBlock(*tree.LeafAt(key)).first(tree.num_classes()); })) {
        ++stats.labelled_points;
      }
    }
  }
  stats.ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return stats;
}

/// The deepest node on `key`'s path and its depth; nullptr when the path leaves known space.
std::pair<const SemanticNode*, int> Descend(const SemanticTree& tree,
                                            const octomap::OcTreeKey& key) {
  const SemanticNode* node = tree.getRoot();
  if (node == nullptr) return {nullptr, 0};
  const int max_depth = static_cast<int>(tree.getTreeDepth());
  for (int depth = 0; depth < max_depth; ++depth) {
    if (!tree.nodeHasChildren(node)) return {node, depth};
    const unsigned int child = octomap::computeChildIdx(key, max_depth - 1 - depth);
    if (!tree.nodeChildExists(node, child)) return {nullptr, depth};
    node = tree.getNodeChild(node, child);
  }
  return {node, max_depth};
}

// Adds leaf `b` of tree B (its log-odds hold over its whole cube) to node `a` of A covering the
// same cube: to a's own value when a is a leaf, else to each of its leaves; space that a does
// not know gets b's value. A leaf at the maximum depth also adds its class counts.
void AddLeaf(SemanticTree& A, SemanticNode* a, const SemanticTree& B, const SemanticNode& b) {
  if (A.nodeHasChildren(a)) {
    for (unsigned int i = 0; i < 8; ++i) {
      if (A.nodeChildExists(a, i)) {
        AddLeaf(A, A.getNodeChild(a, i), B, b);
      } else {
        A.createNodeChild(a, i)->setLogOdds(b.getLogOdds());
      }
    }
    return;
  }
  a->setLogOdds(std::clamp(a->getLogOdds() + b.getLogOdds(), A.getClampingThresMinLog(),
                           A.getClampingThresMaxLog()));
  if (b.block == 0) return;
  const auto counts = B.Block(b).first(B.num_classes());
  // A block the CRF gave a leaf no point labelled holds no evidence.
  if (std::all_of(counts.begin(), counts.end(), [](std::uint16_t c) { return c == 0; })) return;
  Accumulate(A.EnsureBlock(*a).first(A.num_classes()), [&](int l) { return int{counts[l]}; });
}

// Adds the subtree of `b` (tree B) to node `a` (tree A) covering the same cube.
void AddSubtree(SemanticTree& A, SemanticNode* a, const SemanticTree& B, const SemanticNode* b) {
  if (!B.nodeHasChildren(b)) {
    AddLeaf(A, a, B, *b);
    return;
  }
  // A leaf of A over b's children: its value holds in each of them.
  if (!A.nodeHasChildren(a) && a->getLogOdds() != 0) A.expandNode(a);
  for (unsigned int i = 0; i < 8; ++i) {
    if (!B.nodeChildExists(b, i)) continue;  // b knows nothing there
    SemanticNode* child = A.nodeChildExists(a, i) ? A.getNodeChild(a, i) : A.createNodeChild(a, i);
    AddSubtree(A, child, B, B.getNodeChild(b, i));
  }
}

}  // namespace

void SemanticOctree::Add(const SemanticOctree& other) {
  SEMAP_CHECK(&other != this) << "adding an octree to itself";
  if (other.num_classes_ != num_classes_ || other.options_.resolution_m != options_.resolution_m ||
      other.label_set_ != label_set_) {
    throw Error("octree: adding a tree of another resolution or label set");
  }
  const SemanticNode* b = other.tree_->getRoot();
  if (b == nullptr) return;
  SemanticNode* a = tree_->getRoot() != nullptr ? tree_->MutableRoot() : tree_->NewRoot();
  AddSubtree(*tree_, a, *other.tree_, b);
  tree_->ClearLabels();
  inner_dirty_ = true;
  crf_labels_ = false;
}

SemanticOctree::SemanticOctree(OctreeOptions options, int num_classes, std::string label_set)
    : options_(std::move(options)), num_classes_(num_classes), label_set_(std::move(label_set)) {
  options_.Check();
  if (num_classes < 1 || num_classes > 256) {
    throw Error("octree: " + std::to_string(num_classes) + " classes; 1 to 256 are supported");
  }
  tree_ = std::make_unique<SemanticTree>(options_.resolution_m, num_classes);
  tree_->setProbHit(options_.prob_hit);
  tree_->setProbMiss(options_.prob_miss);
  tree_->setClampingThresMin(options_.clamp_min);
  tree_->setClampingThresMax(options_.clamp_max);
  tree_->setOccupancyThres(options_.occupied_threshold);
}

SemanticOctree::~SemanticOctree() = default;
SemanticOctree::SemanticOctree(SemanticOctree&&) noexcept = default;
SemanticOctree& SemanticOctree::operator=(SemanticOctree&&) noexcept = default;

InsertStats SemanticOctree::Insert(const Eigen::Vector3d& origin,
                                   std::span<const Eigen::Vector3f> points,
                                   std::span<const float> scores) {
  const std::size_t k = static_cast<std::size_t>(num_classes_);
  if (!scores.empty() && scores.size() != points.size() * k) {
    throw Error("octree insertion: " + std::to_string(scores.size()) + " class scores for " +
                std::to_string(points.size()) + " points of " + std::to_string(k) + " classes");
  }
  inner_dirty_ = true;
  crf_labels_ = false;
  return InsertCore(*tree_, options_, origin, points, !scores.empty(),
                    [&](std::size_t i, auto leaf_counts) {
                      const float* p = scores.data() + i * k;
                      Accumulate(leaf_counts(), [p](int l) {
                        return static_cast<int>(std::lround(std::clamp(p[l], 0.0F, 1.0F) * 255));
                      });
                      return true;
                    });
}

InsertStats SemanticOctree::InsertLabelled(const Eigen::Vector3d& origin,
                                           std::span<const Eigen::Vector3f> points,
                                           std::span<const std::uint8_t> labels) {
  if (labels.size() != points.size()) {
    throw Error("octree insertion: " + std::to_string(labels.size()) + " labels for " +
                std::to_string(points.size()) + " points");
  }
  inner_dirty_ = true;
  crf_labels_ = false;
  return InsertCore(*tree_, options_, origin, points, true, [&](std::size_t i, auto leaf_counts) {
    const int label = labels[i];
    if (label >= num_classes_) return false;
    Accumulate(leaf_counts(), [label](int l) { return l == label ? 255 : 0; });
    return true;
  });
}

void SemanticOctree::UpdateInner() {
  tree_->updateInnerOccupancy();
  inner_dirty_ = false;
}

void SemanticOctree::EnsureInner() const {
  if (inner_dirty_) {
    tree_->updateInnerOccupancy();
    inner_dirty_ = false;
  }
}

void SemanticOctree::Prune() {
  EnsureInner();
  tree_->prune();
}

PointQuery SemanticOctree::Query(const Eigen::Vector3d& point) const {
  PointQuery result;
  octomap::OcTreeKey key;
  if (!tree_->coordToKeyChecked(point.x(), point.y(), point.z(), key)) return result;
  const auto [node, depth] = Descend(*tree_, key);
  if (node == nullptr) return result;
  result.leaf_size_m = tree_->getNodeSize(static_cast<unsigned>(depth));
  result.occupancy = node->getOccupancy();
  const bool occupied = tree_->isNodeOccupied(node) && !CrfFree(*tree_, *node, crf_labels_);
  result.state = occupied ? SpaceState::kOccupied : SpaceState::kFree;
  if (occupied) result.label = LeafLabel(*tree_, *node, crf_labels_);
  return result;
}

BoxQuery SemanticOctree::QueryBox(const Eigen::Vector3d& min, const Eigen::Vector3d& max) const {
  if (!(max.array() > min.array()).all()) throw Error("octree box query: max must exceed min");
  EnsureInner();
  BoxQuery result;
  result.volume_m3 = (max - min).prod();
  result.occupied_by_class_m3.assign(num_classes_, 0.0);
  const octomap::point3d lo(min.x(), min.y(), min.z()), hi(max.x(), max.y(), max.z());
  octomap::OcTreeKey lo_key, hi_key;
  // Boxes reaching beyond the addressable cube are clipped to it (outside is unknown).
  auto clip = [&](const octomap::point3d& p, octomap::OcTreeKey& key) {
    const double half = tree_->getNodeSize(0) / 2 - options_.resolution_m / 2;
    return tree_->coordToKeyChecked(std::clamp<double>(p.x(), -half, half),
                                    std::clamp<double>(p.y(), -half, half),
                                    std::clamp<double>(p.z(), -half, half), key);
  };
  if (clip(lo, lo_key) && clip(hi, hi_key)) {
    for (auto it = tree_->begin_leafs_bbx(lo_key, hi_key), end = tree_->end_leafs_bbx(); it != end;
         ++it) {
      const octomap::point3d c = it.getCoordinate();
      const double half = it.getSize() / 2;
      double overlap = 1;
      for (int a = 0; a < 3; ++a) {
        overlap *= std::max(
            0.0, std::min<double>(max[a], c(a) + half) - std::max<double>(min[a], c(a) - half));
      }
      if (overlap <= 0) continue;
      const SemanticNode& node = *it;
      if (tree_->isNodeOccupied(node) && !CrfFree(*tree_, node, crf_labels_)) {
        result.occupied_m3 += overlap;
        const int label = LeafLabel(*tree_, node, crf_labels_);
        if (label >= 0) result.occupied_by_class_m3[label] += overlap;
      } else {
        result.free_m3 += overlap;
      }
    }
  }
  result.unknown_m3 = std::max(0.0, result.volume_m3 - result.free_m3 - result.occupied_m3);
  return result;
}

void SemanticOctree::ForEachLeaf(const std::function<bool(const OctreeLeaf&)>& visit) const {
  EnsureInner();
  const unsigned max_depth = tree_->getTreeDepth();
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    const SemanticNode& node = *it;
    const octomap::point3d c = it.getCoordinate();
    OctreeLeaf leaf;
    leaf.centre = {c.x(), c.y(), c.z()};
    leaf.size_m = it.getSize();
    leaf.log_odds = node.getLogOdds();
    leaf.occupied = tree_->isNodeOccupied(node) && !CrfFree(*tree_, node, crf_labels_);
    leaf.max_depth = it.getDepth() == max_depth;
    leaf.label = leaf.occupied ? LeafLabel(*tree_, node, crf_labels_) : -1;
    if (node.block != 0) leaf.scores = tree_->Block(node).first(num_classes_);
    if (!visit(leaf)) return;
  }
}

std::size_t SemanticOctree::num_nodes() const { return tree_->size(); }
std::size_t SemanticOctree::num_leaves() const { return tree_->getNumLeafNodes(); }

std::size_t SemanticOctree::MemoryBytes() const {
  return tree_->memoryUsage() + tree_->pool_bytes();
}

nlohmann::json SemanticOctree::Stats() const {
  std::int64_t occupied = 0, labelled = 0, free = 0;
  ForEachLeaf([&](const OctreeLeaf& leaf) {
    if (leaf.occupied) {
      ++occupied;
      labelled += leaf.label >= 0;
    } else {
      ++free;
    }
    return true;
  });
  return {{"nodes", num_nodes()},        {"leaves", num_leaves()},
          {"occupied_leaves", occupied}, {"free_leaves", free},
          {"labelled_leaves", labelled}, {"memory_mb", std::round(MemoryBytes() / 1e5) / 10}};
}

}  // namespace semap
