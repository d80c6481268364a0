#pragma once
// Private to engine/octree (included only by its .cc files): the OctoMap tree behind
// SemanticOctree. Keeping OctoMap out of the public headers keeps it a private dependency.
//
// Every node is OctoMap's OcTreeNode (float log-odds) plus a 32-bit index into a pool of score
// blocks owned by the tree. The index sits in the base class's tail padding, so a node is as
// small as a plain OcTree's (16 bytes) and free space costs nothing extra. Only leaves at the
// maximum depth that received labelled points (or a CRF label) hold a block; inner nodes never
// do, and a node holding a block is never pruned, so expanding or pruning never duplicates or
// drops an index.

#include <octomap/OccupancyOcTreeBase.h>

#include <cstdint>
#include <span>
#include <vector>

namespace semap::octree_detail {

class SemanticNode : public octomap::OcTreeNode {
 public:
  SemanticNode() = default;
  SemanticNode(const SemanticNode& rhs) = default;
  /// Equal occupancy and neither holds scores: what makes 8 children collapsible.
  bool operator==(const SemanticNode& rhs) const {
    return rhs.value == value && block == 0 && rhs.block == 0;
  }
  void copyData(const SemanticNode& from) {
    OcTreeNode::copyData(from);
    block = from.block;
  }
  /// 0: no scores; otherwise 1 + the block's index in the tree's pool.
  std::uint32_t block = 0;
};

static_assert(sizeof(SemanticNode) == sizeof(octomap::OcTreeNode),
              "the block index must fit in OcTreeNode's tail padding");

/// The label word of a block (after the class counts).
constexpr std::uint16_t kNoLabel = 0xFFFF;
constexpr std::uint16_t kFreeLabel = 0xFFFE;

class SemanticTree : public octomap::OccupancyOcTreeBase<SemanticNode> {
 public:
  SemanticTree(double resolution_m, int num_classes)
      : OccupancyOcTreeBase<SemanticNode>(resolution_m), num_classes_(num_classes) {}
  SemanticTree* create() const override { return new SemanticTree(resolution, num_classes_); }
  std::string getTreeType() const override { return "SemapSemanticOcTree"; }

  int num_classes() const { return num_classes_; }
  /// A block: num_classes uint16 accumulated probabilities (x 255) and one label word.
  int block_stride() const { return num_classes_ + 1; }
  std::span<std::uint16_t> Block(const SemanticNode& node) {
    return {pool_.data() + static_cast<std::size_t>(node.block - 1) * block_stride(),
            static_cast<std::size_t>(block_stride())};
  }
  std::span<const std::uint16_t> Block(const SemanticNode& node) const {
    return {pool_.data() + static_cast<std::size_t>(node.block - 1) * block_stride(),
            static_cast<std::size_t>(block_stride())};
  }
  /// Gives `node` a zeroed block (label kNoLabel) when it has none.
  std::span<std::uint16_t> EnsureBlock(SemanticNode& node) {
    if (node.block == 0) {
      pool_.resize(pool_.size() + block_stride(), 0);
      pool_.back() = kNoLabel;
      node.block = static_cast<std::uint32_t>(pool_.size() / block_stride());
    }
    return Block(node);
  }
  std::size_t pool_bytes() const { return pool_.capacity() * sizeof(std::uint16_t); }
  /// Forgets every block's label (the CRF's), keeping the class counts.
  void ClearLabels() {
    for (std::size_t i = num_classes_; i < pool_.size(); i += block_stride()) pool_[i] = kNoLabel;
  }
  void ClearAll() {
    clear();
    pool_.clear();
  }

  /// The leaf at maximum depth for `key`, creating missing nodes and expanding pruned ones
  /// (which copies the pruned node's occupancy to its children, as OctoMap does).
  SemanticNode* LeafAt(const octomap::OcTreeKey& key) {
    bool created = false;
    if (root == nullptr) {
      root = new SemanticNode();
      ++tree_size;
      created = true;
    }
    SemanticNode* node = root;
    for (int depth = static_cast<int>(tree_depth) - 1; depth >= 0; --depth) {
      const unsigned int child = octomap::computeChildIdx(key, depth);
      if (!nodeChildExists(node, child)) {
        // A childless node that existed before is a pruned leaf: its children inherit it.
        if (!nodeHasChildren(node) && !created) {
          expandNode(node);
        } else {
          createNodeChild(node, child);
          created = true;
        }
      }
      node = getNodeChild(node, child);
    }
    return node;
  }

  /// Whole-tree access for the file reader.
  SemanticNode* MutableRoot() { return root; }
  SemanticNode* NewRoot() {
    ClearAll();
    root = new SemanticNode();
    tree_size = 1;
    return root;
  }

 private:
  int num_classes_;
  std::vector<std::uint16_t> pool_;
};

}  // namespace semap::octree_detail
