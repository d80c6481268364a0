#include "segmentation/forest.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numeric>
#include <random>

#include "core/error.h"

namespace semap {

void ForestOptions::Check() const {
  auto fail = [](const std::string& what) { throw Error("forest options: " + what); };
  if (num_trees < 1 || num_trees > 256) fail("num_trees must be in 1..256");
  if (max_depth < 1 || max_depth > 30) fail("max_depth must be in 1..30");
  if (min_samples_split < 2) fail("min_samples_split must be at least 2");
  if (tests_per_node < 1) fail("tests_per_node must be at least 1");
  if (thresholds_per_test < 1) fail("thresholds_per_test must be at least 1");
  if (max_split_samples < 10) fail("max_split_samples must be at least 10");
  if (max_offset_cells < 0 || max_offset_cells > 100) fail("max_offset_cells must be in 0..100");
  if (max_rect_cells < 1 || max_rect_cells > 27) fail("max_rect_cells must be in 1..27");
  if (!(point_test_fraction >= 0 && diff_test_fraction >= 0 &&
        point_test_fraction + diff_test_fraction <= 1)) {
    fail("point_test_fraction and diff_test_fraction must be >= 0 with a sum <= 1");
  }
  if (!(bag_fraction > 0 && bag_fraction <= 1)) fail("bag_fraction must be in (0, 1]");
}

nlohmann::json ForestOptions::ToJson() const {
  return {{"num_trees", num_trees},
          {"max_depth", max_depth},
          {"min_samples_split", min_samples_split},
          {"tests_per_node", tests_per_node},
          {"thresholds_per_test", thresholds_per_test},
          {"max_split_samples", max_split_samples},
          {"max_offset_cells", max_offset_cells},
          {"max_rect_cells", max_rect_cells},
          {"point_test_fraction", point_test_fraction},
          {"diff_test_fraction", diff_test_fraction},
          {"bag_fraction", bag_fraction},
          {"seed", seed}};
}

Forest::Forest(int num_classes, std::vector<int32_t> roots, std::vector<ForestNode> nodes,
               std::vector<float> leaves)
    : num_classes_(num_classes),
      roots_(std::move(roots)),
      nodes_(std::move(nodes)),
      leaves_(std::move(leaves)) {}

void Forest::Predict(const float* point, const ContextIntegrals& ctx, int cell_x, int cell_y,
                     float* probs) const {
  std::fill(probs, probs + num_classes_, 0.0F);
  for (const int32_t root : roots_) {
    int32_t n = root;
    while (nodes_[n].child >= 0) {
      const ForestNode& node = nodes_[n];
      n = node.child + (node.test.Value(point, ctx, cell_x, cell_y) < node.test.threshold ? 0 : 1);
    }
    const float* leaf = leaves_.data() + static_cast<std::size_t>(~nodes_[n].child) * num_classes_;
    for (int c = 0; c < num_classes_; ++c) probs[c] += leaf[c];
  }
  const float inv = 1.0F / static_cast<float>(roots_.size());
  for (int c = 0; c < num_classes_; ++c) probs[c] *= inv;
}

void Forest::Validate(int point_channels, int context_channels, const std::string& source) const {
  const auto num_leaves = static_cast<int64_t>(leaves_.size() / std::max(num_classes_, 1));
  const auto num_nodes = static_cast<int64_t>(nodes_.size());
  for (const int32_t r : roots_) {
    if (r < 0 || r >= num_nodes) throw Error(source, "forest root out of range");
  }
  for (int64_t i = 0; i < num_nodes; ++i) {
    const ForestNode& n = nodes_[i];
    if (n.child >= 0) {
      if (n.child + 1 >= num_nodes) throw Error(source, "forest node child out of range");
      // Children follow their parent (as training lays trees out), so no walk can cycle.
      if (n.child <= i) {
        throw Error(source, "forest node " + std::to_string(i) + " points back to node " +
                                std::to_string(n.child) + " (a cycle: the file is corrupt)");
      }
      if (!std::isfinite(n.test.threshold)) {
        throw Error(source, "forest node " + std::to_string(i) + " has a non-finite threshold");
      }
      const SplitTest& t = n.test;
      const int limit = t.kind == SplitKind::kPoint ? point_channels : context_channels;
      if (static_cast<int>(t.kind) > 2 || t.a >= limit ||
          (t.kind == SplitKind::kRectDiff && t.b >= limit)) {
        throw Error(source, "forest split test with an invalid kind or channel");
      }
    } else if (~n.child >= num_leaves) {
      throw Error(source, "forest leaf index out of range");
    }
  }
  for (const float p : leaves_) {
    if (!(p >= 0.0F && p <= 1.0F + 1e-5F)) {
      throw Error(source, "forest leaf with a class probability of " + std::to_string(p));
    }
  }
}

namespace {

double Entropy(const double* h, int n) {
  double total = 0;
  for (int c = 0; c < n; ++c) total += h[c];
  if (total <= 0) return 0;
  double e = 0;
  for (int c = 0; c < n; ++c) {
    if (h[c] > 0) {
      const double p = h[c] / total;
      e -= p * std::log(p);
    }
  }
  return e;
}

class TreeBuilder {
 public:
  TreeBuilder(const TrainingSamples& data, const ForestOptions& options, uint32_t seed)
      : data_(data), options_(options), rng_(seed), nc_(data.num_classes) {}

  // Grows one tree on `indices`; nodes get local indices, leaves ~local leaf numbers.
  void Grow(std::vector<uint32_t> indices) {
    nodes_.assign(1, ForestNode{});
    Build(0, indices.data(), indices.data() + indices.size(), 0);
  }

  std::vector<ForestNode>& nodes() { return nodes_; }
  int num_leaves() const { return num_leaves_; }

 private:
  float ValueOf(const SplitTest& t, uint32_t i) const {
    const TrainingSamples::Sample& s = data_.samples[i];
    return t.Value(data_.PointOf(i), data_.images[s.image], s.cell_x, s.cell_y);
  }

  void RandomRect(int8_t* r) {
    std::uniform_int_distribution<int> offset(-options_.max_offset_cells,
                                              options_.max_offset_cells);
    std::uniform_int_distribution<int> side(1, options_.max_rect_cells);
    const int x0 = offset(rng_), y0 = offset(rng_);
    r[0] = static_cast<int8_t>(x0);
    r[1] = static_cast<int8_t>(y0);
    r[2] = static_cast<int8_t>(x0 + side(rng_));
    r[3] = static_cast<int8_t>(y0 + side(rng_));
  }

  SplitTest RandomTest() {
    SplitTest t;
    const double u = std::uniform_real_distribution<double>(0, 1)(rng_);
    if (u < options_.point_test_fraction) {
      t.kind = SplitKind::kPoint;
      t.a = static_cast<uint8_t>(
          std::uniform_int_distribution<int>(0, data_.point_channels - 1)(rng_));
      return t;
    }
    std::uniform_int_distribution<int> channel(0, data_.context_channels - 1);
    t.a = static_cast<uint8_t>(channel(rng_));
    RandomRect(t.ra);
    if (u < options_.point_test_fraction + options_.diff_test_fraction) {
      t.kind = SplitKind::kRectDiff;
      // Half of the differences compare one channel with itself elsewhere ("brighter above").
      t.b = std::bernoulli_distribution(0.5)(rng_) ? t.a : static_cast<uint8_t>(channel(rng_));
      RandomRect(t.rb);
    } else {
      t.kind = SplitKind::kRect;
    }
    return t;
  }

  void Build(int32_t node, uint32_t* begin, uint32_t* end, int depth) {
    const auto n = static_cast<std::size_t>(end - begin);
    std::vector<double> hist(nc_, 0.0);
    for (const uint32_t* i = begin; i != end; ++i) {
      const uint8_t l = data_.samples[*i].label;
      hist[l] += data_.class_weight[l];
    }
    const int distinct =
        static_cast<int>(std::count_if(hist.begin(), hist.end(), [](double h) { return h > 0; }));
    if (depth >= options_.max_depth || n < static_cast<std::size_t>(options_.min_samples_split) ||
        distinct <= 1) {
      nodes_[node].child = ~num_leaves_++;
      return;
    }

    // Score tests on an evenly spread subset of the node's samples to keep the top levels
    // cheap. Samples stay in image order (the bag is sorted, partitions are stable), so the
    // subset reads each image's integrals together instead of jumping between images.
    const std::size_t m = std::min<std::size_t>(n, options_.max_split_samples);
    std::vector<uint32_t> sub(m);
    const double step = static_cast<double>(n) / static_cast<double>(m);
    const double offset = std::uniform_real_distribution<double>(0, step)(rng_);
    for (std::size_t i = 0; i < m; ++i) {
      sub[i] = begin[std::min(n - 1, static_cast<std::size_t>(offset + step * i))];
    }
    std::vector<double> sub_hist(nc_, 0.0);
    for (std::size_t i = 0; i < m; ++i) {
      const uint8_t l = data_.samples[sub[i]].label;
      sub_hist[l] += data_.class_weight[l];
    }
    const double parent_entropy = Entropy(sub_hist.data(), nc_);
    const double parent_total = std::accumulate(sub_hist.begin(), sub_hist.end(), 0.0);

    const int num_t = options_.thresholds_per_test;
    std::vector<float> values(m), thresholds(num_t);
    std::vector<double> bins(static_cast<std::size_t>(num_t + 1) * nc_);
    double best_gain = 1e-9;
    SplitTest best;
    bool found = false;
    std::uniform_int_distribution<std::size_t> pick(0, m - 1);
    for (int trial = 0; trial < options_.tests_per_node; ++trial) {
      SplitTest t = RandomTest();
      for (std::size_t i = 0; i < m; ++i) values[i] = ValueOf(t, sub[i]);
      for (int j = 0; j < num_t; ++j) thresholds[j] = values[pick(rng_)];
      std::sort(thresholds.begin(), thresholds.end());
      std::fill(bins.begin(), bins.end(), 0.0);
      for (std::size_t i = 0; i < m; ++i) {
        const auto b =
            std::upper_bound(thresholds.begin(), thresholds.end(), values[i]) - thresholds.begin();
        const uint8_t l = data_.samples[sub[i]].label;
        bins[b * nc_ + l] += data_.class_weight[l];
      }
      // Threshold j sends left the samples of bins 0..j (values < thresholds[j]).
      std::vector<double> left(nc_, 0.0), right(nc_);
      for (int j = 0; j < num_t; ++j) {
        for (int c = 0; c < nc_; ++c) left[c] += bins[j * nc_ + c];
        if (j + 1 < num_t && thresholds[j + 1] == thresholds[j]) continue;
        double lt = 0;
        for (int c = 0; c < nc_; ++c) {
          right[c] = sub_hist[c] - left[c];
          lt += left[c];
        }
        const double rt = parent_total - lt;
        if (lt <= 0 || rt <= 0) continue;
        const double gain =
            parent_entropy -
            (lt * Entropy(left.data(), nc_) + rt * Entropy(right.data(), nc_)) / parent_total;
        if (gain > best_gain) {
          best_gain = gain;
          best = t;
          best.threshold = thresholds[j];
          found = true;
        }
      }
    }
    if (!found) {
      nodes_[node].child = ~num_leaves_++;
      return;
    }
    uint32_t* mid = std::stable_partition(
        begin, end, [&](uint32_t i) { return ValueOf(best, i) < best.threshold; });
    if (mid == begin || mid == end) {
      nodes_[node].child = ~num_leaves_++;
      return;
    }
    const auto left_child = static_cast<int32_t>(nodes_.size());
    nodes_[node].test = best;
    nodes_[node].child = left_child;
    nodes_.resize(nodes_.size() + 2);
    Build(left_child, begin, mid, depth + 1);
    Build(left_child + 1, mid, end, depth + 1);
  }

  const TrainingSamples& data_;
  const ForestOptions& options_;
  std::mt19937 rng_;
  int nc_;
  std::vector<ForestNode> nodes_;
  int num_leaves_ = 0;
};

}  // namespace

Forest Forest::Train(const TrainingSamples& data, const ForestOptions& options,
                     Progress& progress) {
  options.Check();
  SEMAP_CHECK(data.num_classes > 0 && data.num_classes <= 255);
  SEMAP_CHECK(data.point.size() == data.samples.size() * data.point_channels);
  SEMAP_CHECK(static_cast<int>(data.class_weight.size()) == data.num_classes);
  if (data.samples.empty()) throw Error("forest training: no labelled training pixels");
  const int nc = data.num_classes;
  const int trees = options.num_trees;
  std::vector<std::vector<ForestNode>> tree_nodes(trees);
  std::vector<std::vector<float>> tree_leaves(trees);
  progress.BeginStage("forest", trees);
  std::atomic<bool> cancelled{false};
#pragma omp parallel for schedule(dynamic, 1)
  for (int t = 0; t < trees; ++t) {
    if (cancelled) continue;
    std::mt19937 rng(options.seed * 7919U + static_cast<uint32_t>(t) * 104729U + 1U);
    std::vector<uint32_t> all(data.samples.size());
    std::iota(all.begin(), all.end(), 0U);
    std::vector<uint32_t> bag;
    std::bernoulli_distribution in_bag(options.bag_fraction);
    for (const uint32_t i : all) {
      if (in_bag(rng)) bag.push_back(i);
    }
    if (bag.empty()) bag = all;
    TreeBuilder builder(data, options, rng());
    builder.Grow(std::move(bag));
    std::vector<ForestNode>& nodes = builder.nodes();
    // Leaves are filled with every sample (not only the bag): better estimates for free.
    std::vector<double> hist(static_cast<std::size_t>(builder.num_leaves()) * nc, 0.0);
    for (const uint32_t i : all) {
      const TrainingSamples::Sample& s = data.samples[i];
      int32_t n = 0;
      while (nodes[n].child >= 0) {
        const SplitTest& test = nodes[n].test;
        n = nodes[n].child +
            (test.Value(data.PointOf(i), data.images[s.image], s.cell_x, s.cell_y) < test.threshold
                 ? 0
                 : 1);
      }
      hist[static_cast<std::size_t>(~nodes[n].child) * nc + s.label] += data.class_weight[s.label];
    }
    std::vector<float>& leaves = tree_leaves[t];
    leaves.resize(hist.size());
    for (int l = 0; l < builder.num_leaves(); ++l) {
      const double* h = hist.data() + static_cast<std::size_t>(l) * nc;
      const double total = std::accumulate(h, h + nc, 0.0);
      for (int c = 0; c < nc; ++c) {
        leaves[static_cast<std::size_t>(l) * nc + c] =
            total > 0 ? static_cast<float>(h[c] / total) : 1.0F / static_cast<float>(nc);
      }
    }
    tree_nodes[t] = std::move(nodes);
    if (!progress.TryAdvance()) cancelled = true;
  }
  progress.ThrowIfCancelled();
  progress.EndStage();

  std::vector<int32_t> roots;
  std::vector<ForestNode> nodes;
  std::vector<float> leaves;
  for (int t = 0; t < trees; ++t) {
    const auto node_offset = static_cast<int32_t>(nodes.size());
    const auto leaf_offset = static_cast<int32_t>(leaves.size() / nc);
    roots.push_back(node_offset);
    for (ForestNode n : tree_nodes[t]) {
      n.child = n.child >= 0 ? n.child + node_offset : ~(~n.child + leaf_offset);
      nodes.push_back(n);
    }
    leaves.insert(leaves.end(), tree_leaves[t].begin(), tree_leaves[t].end());
  }
  return Forest(nc, std::move(roots), std::move(nodes), std::move(leaves));
}

std::vector<float> Forest::PredictGrid(const FeatureStack& f, int stride) const {
  SEMAP_CHECK(stride >= 1 && stride % f.point_stride == 0);
  const int cell = f.context.cell_px;
  const int gw = (f.width - 1) / stride + 1;
  const int gh = (f.height - 1) / stride + 1;
  std::vector<float> grid(static_cast<std::size_t>(gw) * gh * num_classes_);
#pragma omp parallel for schedule(static)
  for (int gy = 0; gy < gh; ++gy) {
    const int y = gy * stride;
    for (int gx = 0; gx < gw; ++gx) {
      const int x = gx * stride;
      Predict(f.PointAt(x, y), f.context, x / cell, y / cell,
              grid.data() + (static_cast<std::size_t>(gy) * gw + gx) * num_classes_);
    }
  }
  return grid;
}

}  // namespace semap
