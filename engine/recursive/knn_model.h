#pragma once
// The data term of the recursive labeller: a k-nearest-neighbour classifier over normalised
// superpixel features (nanoflann kd-tree) whose class posterior follows eq. (4) of the paper
// (after Tighe and Lazebnik): with f(l) / f'(l) the neighbours with / without label l and
// F(l) / F'(l) the training samples with / without it,
//
//   P(l | z) ~ (f(l) + eps) F'(l) / ((f'(l) + eps) F(l)),   normalised over the labels,
//
// so that frequent classes do not win by their frequency alone; eps = 0.5 keeps the ratio finite
// when all k neighbours agree. The model file also holds the pairwise weights
// (docs/file-formats.md).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "recursive/features.h"

namespace semap {

/// Which part of the 21-D feature the classifier sees (the paper's Table 2 ablations).
enum class FeatureSet : std::uint8_t { kAll = 0, kImage = 1, k3d = 2 };
FeatureSet ParseFeatureSet(const std::string& name);  ///< "all", "image", "3d"; else semap::Error
std::string FeatureSetName(FeatureSet set);

/// Potts weight of an edge (the paper's eqs. 5 and 6 as a cost for differing labels):
///   w_ij = colour_weight exp(-|c_i - c_j| / colour_scale) + metric_weight exp(-|p_i - p_j| /
///   metric_scale)
/// with c the mean Lab colours and p the 3D centroids.
struct PairwiseWeights {
  float colour_weight = 1.0F;
  float colour_scale = 10.0F;  ///< Lab units
  float metric_weight = 1.0F;
  float metric_scale = 1.0F;  ///< metres
  float Weight(float colour_distance, float metric_distance) const;
  void Check() const;
};

/// Eq. (4): the normalised posterior from the neighbours' label counts and the training class
/// counts (both of size num_labels); `k` is the number of neighbours. Classes absent from the
/// training set get probability 0.
void NormalisedKnnPosterior(std::span<const int> neighbour_counts,
                            std::span<const std::int64_t> class_counts, int k,
                            std::span<float> posterior);

struct RecursiveModel {
  std::string label_set = "object4";
  int num_labels = 4;
  FeatureSet feature_set = FeatureSet::kAll;
  int k = 10;
  PairwiseWeights pairwise;
  std::vector<FeatureVector> samples;  ///< raw training features
  std::vector<std::uint8_t> labels;    ///< one class per sample
  std::vector<std::int64_t> class_counts;

  /// Writes the binary model atomically. Throws semap::Error on write failure.
  void Save(const std::filesystem::path& path) const;
  /// Throws semap::Error naming the file for a missing, truncated or foreign file, another
  /// version, or inconsistent contents.
  static RecursiveModel Load(const std::filesystem::path& path);
};

/// The kd-tree over a model's samples, normalised per dimension (zero mean, unit variance) and
/// restricted to its feature set. Keeps a reference to the model.
///
/// `approximation` = eps > 0 makes the search approximate (nanoflann's eps): a branch is skipped
/// unless it may hold a point whose squared distance is below the current k-th one divided by
/// 1 + eps, so the i-th neighbour found is within a factor 1 + eps of the exact i-th squared
/// distance. In 21 dimensions the exact search visits most leaves; see
/// RecursiveOptions::knn_approximation for the measured trade-off.
class KnnClassifier {
 public:
  /// Throws semap::Error for a model without samples, with k outside [1, 64], or a negative or
  /// non-finite approximation.
  explicit KnnClassifier(const RecursiveModel& model, float approximation = 0.0F);
  ~KnnClassifier();
  KnnClassifier(const KnnClassifier&) = delete;
  KnnClassifier& operator=(const KnnClassifier&) = delete;

  /// The model's k (at most the sample count) nearest samples of `feature`, nearest first: their
  /// indices and squared normalised distances (spans of at least k entries). Returns the count.
  int Neighbours(const FeatureVector& feature, std::span<std::uint32_t> ids,
                 std::span<float> squared_distances) const;
  /// Eq. (4) posterior of one feature vector (num_labels values).
  void Posterior(const FeatureVector& feature, std::span<float> posterior) const;

 private:
  struct Index;
  const RecursiveModel& model_;
  float approximation_;
  std::vector<int> dims_;
  std::vector<float> mean_, inv_std_;
  std::unique_ptr<Index> index_;
};

}  // namespace semap
