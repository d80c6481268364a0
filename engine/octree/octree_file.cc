// The octree's files: the occupancy as OctoMap's .ot, the semantic tree in Semap's own binary
// format (docs/file-formats.md, "Semantic octree"), labelled leaf centres as PLY.

#include <octomap/OcTree.h>

#include <cmath>
#include <cstring>
#include <sstream>

#include "core/error.h"
#include "core/label_set.h"
#include "core/mesh.h"
#include "io/atomic_file.h"
#include "io/ply.h"
#include "octree/octree_internal.h"
#include "octree/semantic_octree.h"

namespace semap {

using octree_detail::kFreeLabel;
using octree_detail::kNoLabel;
using octree_detail::SemanticNode;
using octree_detail::SemanticTree;

namespace {

constexpr char kMagic[8] = {'S', 'E', 'M', 'A', 'P', 'O', 'C', 'T'};
constexpr std::uint32_t kVersion = 1;
constexpr std::uint8_t kHasBlock = 1;

/// An OcTree whose structure can be built node by node (OctoMap only exposes child creation).
class OcTreeCopy : public octomap::OcTree {
 public:
  using octomap::OcTree::OcTree;
  octomap::OcTreeNode* NewRoot() {
    clear();
    root = new octomap::OcTreeNode();
    tree_size = 1;
    return root;
  }
};

void CopyOccupancy(const SemanticTree& from, const SemanticNode* node, OcTreeCopy& to,
                   octomap::OcTreeNode* copy) {
  copy->setLogOdds(node->getLogOdds());
  if (!from.nodeHasChildren(node)) return;
  for (unsigned int i = 0; i < 8; ++i) {
    if (from.nodeChildExists(node, i)) {
      CopyOccupancy(from, from.getNodeChild(node, i), to, to.createNodeChild(copy, i));
    }
  }
}

template <typename T>
void Put(std::ostream& out, T value) {
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));
}

void WriteNodes(std::ostream& out, const SemanticTree& tree, const SemanticNode* node) {
  std::uint8_t mask = 0;
  if (tree.nodeHasChildren(node)) {
    for (unsigned int i = 0; i < 8; ++i) {
      if (tree.nodeChildExists(node, i)) mask |= static_cast<std::uint8_t>(1U << i);
    }
  }
  Put(out, node->getLogOdds());
  Put(out, mask);
  Put(out, static_cast<std::uint8_t>(node->block != 0 ? kHasBlock : 0));
  if (node->block != 0) {
    for (std::uint16_t v : tree.Block(*node)) Put(out, v);
  }
  for (unsigned int i = 0; i < 8; ++i) {
    if (mask & (1U << i)) WriteNodes(out, tree, tree.getNodeChild(node, i));
  }
}

/// Reads a byte string front to back; running out is a truncated file.
class Reader {
 public:
  Reader(const std::filesystem::path& path, std::string bytes)
      : path_(path), bytes_(std::move(bytes)) {}
  template <typename T>
  T Get(const char* what) {
    T value;
    Need(sizeof(T), what);
    std::memcpy(&value, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  std::string GetString(std::size_t size, const char* what) {
    Need(size, what);
    std::string s = bytes_.substr(pos_, size);
    pos_ += size;
    return s;
  }
  [[noreturn]] void Fail(const std::string& problem) const {
    throw Error(path_, problem + " (at byte " + std::to_string(pos_) + ")");
  }
  bool at_end() const { return pos_ == bytes_.size(); }
  std::size_t pos() const { return pos_; }

 private:
  void Need(std::size_t size, const char* what) const {
    if (bytes_.size() - pos_ < size) {
      Fail(std::string("truncated: the file ends inside the ") + what);
    }
  }
  const std::filesystem::path& path_;
  std::string bytes_;
  std::size_t pos_ = 0;
};

// Progress is reported (and a cancel noticed) every this many nodes.
constexpr std::uint64_t kNodesPerStep = 1 << 16;

void ReadNodes(Reader& in, SemanticTree& tree, SemanticNode* node, int depth, int max_depth,
               std::uint64_t& nodes, Progress& progress) {
  if (++nodes % kNodesPerStep == 0) progress.Advance(kNodesPerStep);
  const float log_odds = in.Get<float>("node occupancy");
  const auto mask = in.Get<std::uint8_t>("node child mask");
  const auto flags = in.Get<std::uint8_t>("node flags");
  if (!std::isfinite(log_odds)) in.Fail("a node's occupancy is not finite");
  if (flags & ~kHasBlock) in.Fail("unknown node flags " + std::to_string(flags));
  if (depth == max_depth && mask != 0) in.Fail("a leaf at the finest level has children");
  node->setLogOdds(log_odds);
  if (flags & kHasBlock) {
    if (depth != max_depth || mask != 0) in.Fail("class scores on a node that is not a leaf");
    auto block = tree.EnsureBlock(*node);
    for (auto& v : block) v = in.Get<std::uint16_t>("class scores");
    const std::uint16_t label = block.back();
    if (label != kNoLabel && label != kFreeLabel && label >= tree.num_classes()) {
      in.Fail("leaf label " + std::to_string(label) + " outside the " +
              std::to_string(tree.num_classes()) + " classes");
    }
  }
  for (unsigned int i = 0; i < 8; ++i) {
    if (mask & (1U << i)) {
      ReadNodes(in, tree, tree.createNodeChild(node, i), depth + 1, max_depth, nodes, progress);
    }
  }
}

}  // namespace

void SemanticOctree::WriteOt(const std::filesystem::path& path) const {
  EnsureInner();
  OcTreeCopy copy(options_.resolution_m);
  copy.setProbHit(options_.prob_hit);
  copy.setProbMiss(options_.prob_miss);
  copy.setClampingThresMin(options_.clamp_min);
  copy.setClampingThresMax(options_.clamp_max);
  copy.setOccupancyThres(options_.occupied_threshold);
  if (tree_->getRoot() != nullptr) CopyOccupancy(*tree_, tree_->getRoot(), copy, copy.NewRoot());
  WriteFileAtomically(path, [&](std::ostream& out) {
    if (!copy.write(out)) throw Error(path, "OctoMap could not write the tree");
  });
}

void SemanticOctree::Write(const std::filesystem::path& path) const {
  EnsureInner();
  if (label_set_.size() > 0xFFFF) throw Error(path, "label set name too long");
  WriteFileAtomically(path, [&](std::ostream& out) {
    out.write(kMagic, sizeof(kMagic));
    Put(out, kVersion);
    Put(out, options_.resolution_m);
    Put(out, options_.max_range_m);
    for (double p : {options_.prob_hit, options_.prob_miss, options_.clamp_min, options_.clamp_max,
                     options_.occupied_threshold}) {
      Put(out, p);
    }
    Put(out, static_cast<std::uint8_t>(options_.discretize));
    Put(out, static_cast<std::uint8_t>(crf_labels_));
    Put(out, static_cast<std::uint16_t>(num_classes_));
    Put(out, static_cast<std::uint16_t>(label_set_.size()));
    out.write(label_set_.data(), static_cast<std::streamsize>(label_set_.size()));
    Put(out, static_cast<std::uint64_t>(tree_->size()));
    if (tree_->getRoot() != nullptr) WriteNodes(out, *tree_, tree_->getRoot());
  });
}

SemanticOctree SemanticOctree::Read(const std::filesystem::path& path, Progress& progress) {
  Reader in(path, ReadFileBytes(path));
  if (in.GetString(sizeof(kMagic), "header") != std::string(kMagic, sizeof(kMagic))) {
    throw Error(path, "not a Semap semantic octree (bad magic)");
  }
  const auto version = in.Get<std::uint32_t>("header");
  if (version != kVersion) {
    throw Error(path, "semantic octree version " + std::to_string(version) +
                          "; this build reads version " + std::to_string(kVersion));
  }
  OctreeOptions options;
  options.resolution_m = in.Get<double>("header");
  options.max_range_m = in.Get<double>("header");
  for (double* p : {&options.prob_hit, &options.prob_miss, &options.clamp_min, &options.clamp_max,
                    &options.occupied_threshold}) {
    *p = in.Get<double>("header");
  }
  options.discretize = in.Get<std::uint8_t>("header") != 0;
  const bool crf = in.Get<std::uint8_t>("header") != 0;
  const int num_classes = in.Get<std::uint16_t>("header");
  const std::string label_set = in.GetString(in.Get<std::uint16_t>("header"), "label set name");
  if (!label_set.empty() && !LabelSet::Exists(label_set)) {
    in.Fail("names the label set '" + label_set + "', which is not one of Semap's");
  }
  const auto count = in.Get<std::uint64_t>("header");
  try {
    options.Check();
  } catch (const Error& e) {
    throw Error(path, std::string("bad options in the header: ") + e.what());
  }
  SemanticOctree octree(options, std::max(1, num_classes), label_set);
  if (num_classes < 1) in.Fail("no classes");
  std::uint64_t nodes = 0;
  progress.BeginStage("read octree", static_cast<std::int64_t>(count));
  if (count > 0) {
    SemanticTree& tree = *octree.tree_;
    ReadNodes(in, tree, tree.NewRoot(), 0, static_cast<int>(tree.getTreeDepth()), nodes, progress);
  }
  progress.EndStage();
  if (nodes != count) {
    in.Fail("header promises " + std::to_string(count) + " nodes, the file holds " +
            std::to_string(nodes));
  }
  if (!in.at_end()) in.Fail("unexpected bytes after the last node");
  octree.crf_labels_ = crf;
  return octree;
}

void SemanticOctree::WriteLabelledPly(const std::filesystem::path& path,
                                      std::span<const std::array<std::uint8_t, 3>> colors) const {
  if (static_cast<int>(colors.size()) < num_classes_) {
    throw Error(path, "labelled voxels: " + std::to_string(colors.size()) + " colours for " +
                          std::to_string(num_classes_) + " classes");
  }
  PointCloud cloud;
  ForEachLeaf([&](const OctreeLeaf& leaf) {
    if (leaf.label >= 0) {
      cloud.points.push_back(leaf.centre.cast<float>());
      cloud.colors.push_back(colors[leaf.label]);
      cloud.labels.push_back(static_cast<std::uint8_t>(leaf.label));
    }
    return true;
  });
  WritePly(path, cloud);
}

}  // namespace semap
