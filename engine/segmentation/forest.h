#pragma once
// A randomised decision forest over FeatureStack channels (semantic texton forest / TextonBoost
// split tests): a point channel against a threshold, the mean of a context channel over a
// rectangle offset from the pixel, or the difference of two such rectangle means. Nodes of all
// trees live in one flat array (children adjacent), leaves in one flat array of class
// distributions, so that dense prediction is a tight loop without allocation.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/progress.h"
#include "segmentation/features.h"

namespace semap {

struct ForestOptions {
  int num_trees = 8;
  int max_depth = 16;
  int min_samples_split = 16;        ///< a node with fewer (bagged) samples becomes a leaf
  int tests_per_node = 200;          ///< random candidate tests tried at each node
  int thresholds_per_test = 12;      ///< candidate thresholds per test, drawn from sample values
  int max_split_samples = 4000;      ///< tests are scored on at most this many of a node's samples
  int max_offset_cells = 24;         ///< rectangle corners at most this far from the pixel's cell
  int max_rect_cells = 12;           ///< rectangle sides 1..max_rect_cells cells
  double point_test_fraction = 0.3;  ///< share of candidate tests on point channels
  double diff_test_fraction = 0.35;  ///< share of rectangle-difference tests; the rest single
  double bag_fraction = 0.5;  ///< share of the samples each tree is grown on (all fill leaves)
  uint32_t seed = 1;

  /// Throws semap::Error explaining the first unusable option.
  void Check() const;
  nlohmann::json ToJson() const;
};

enum class SplitKind : uint8_t { kPoint = 0, kRect = 1, kRectDiff = 2 };

/// Goes left when Value(...) < threshold. Rectangles are [x0, x1) x [y0, y1) in cells relative to
/// the pixel's cell. Plain bytes (explicit padding) so that models are written as they are.
struct SplitTest {
  SplitKind kind = SplitKind::kPoint;
  uint8_t a = 0, b = 0;  ///< channels: point channel (kPoint) or context channels
  uint8_t reserved = 0;
  int8_t ra[4] = {0, 0, 0, 0};
  int8_t rb[4] = {0, 0, 0, 0};
  float threshold = 0;

  float Value(const float* point, const ContextIntegrals& ctx, int cell_x, int cell_y) const {
    switch (kind) {
      case SplitKind::kPoint:
        return point[a];
      case SplitKind::kRect:
        return ctx.RectMean(a, cell_x + ra[0], cell_y + ra[1], cell_x + ra[2], cell_y + ra[3]);
      case SplitKind::kRectDiff:
        break;
    }
    return ctx.RectMean(a, cell_x + ra[0], cell_y + ra[1], cell_x + ra[2], cell_y + ra[3]) -
           ctx.RectMean(b, cell_x + rb[0], cell_y + rb[1], cell_x + rb[2], cell_y + rb[3]);
  }
};
static_assert(sizeof(SplitTest) == 16);

struct ForestNode {
  SplitTest test;
  /// >= 0: index of the left child (the right child follows it); < 0: leaf number ~child.
  int32_t child = -1;
};
static_assert(sizeof(ForestNode) == 20);

/// Training pixels of many images: each sample names its image's context integrals, its cell
/// and its point channels.
struct TrainingSamples {
  int num_classes = 0;
  int point_channels = 0;
  int context_channels = 0;
  std::vector<ContextIntegrals> images;
  struct Sample {
    int32_t image = 0;
    int16_t cell_x = 0, cell_y = 0;
    uint8_t label = 0;
  };
  std::vector<Sample> samples;
  std::vector<float> point;         ///< samples x point_channels
  std::vector<float> class_weight;  ///< per class, for class balancing

  const float* PointOf(std::size_t i) const { return point.data() + i * point_channels; }
};

class Forest {
 public:
  Forest() = default;
  Forest(int num_classes, std::vector<int32_t> roots, std::vector<ForestNode> nodes,
         std::vector<float> leaves);

  /// Grows the trees (in parallel with OpenMP, deterministic for a given seed). Progress stage
  /// "forest", one unit per tree.
  static Forest Train(const TrainingSamples& data, const ForestOptions& options,
                      Progress& progress);

  /// Averages the leaf distributions of all trees into probs[0..num_classes).
  void Predict(const float* point, const ContextIntegrals& ctx, int cell_x, int cell_y,
               float* probs) const;
  /// Predict at every `stride`-th pixel of every `stride`-th row of `f` (stride a multiple of
  /// f.point_stride): grid_w x grid_h x num_classes floats, grid_w = (width - 1) / stride + 1.
  /// Rows run in parallel with OpenMP.
  std::vector<float> PredictGrid(const FeatureStack& f, int stride) const;

  int num_classes() const { return num_classes_; }
  int num_trees() const { return static_cast<int>(roots_.size()); }
  const std::vector<int32_t>& roots() const { return roots_; }
  const std::vector<ForestNode>& nodes() const { return nodes_; }
  const std::vector<float>& leaves() const { return leaves_; }  ///< leaves x num_classes
  /// Throws semap::Error naming `source` when child or channel indices are out of range.
  void Validate(int point_channels, int context_channels, const std::string& source) const;

 private:
  int num_classes_ = 0;
  std::vector<int32_t> roots_;
  std::vector<ForestNode> nodes_;
  std::vector<float> leaves_;
};

}  // namespace semap
