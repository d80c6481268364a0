#pragma once
// The unary pixel classifier, of one of two kinds: textons + a randomised forest over texton,
// colour, orientation, location and optional depth features (features.h, forest.h), or a small
// fully convolutional network (network.h). Trained on labelled images, saved as a versioned
// binary model file (docs/file-formats.md, "Segmentation model").

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/label_set.h"
#include "core/progress.h"
#include "io/class_scores.h"
#include "io/json_fields.h"
#include "segmentation/features.h"
#include "segmentation/forest.h"
#include "segmentation/network.h"

namespace semap {

enum class UnaryKind { kForest, kNetwork };
inline constexpr json::Names kUnaryKindNames{std::to_array<json::Named<UnaryKind>>(
    {{UnaryKind::kForest, "forest"}, {UnaryKind::kNetwork, "fcn"}})};

struct SegmentationOptions {
  UnaryKind kind = UnaryKind::kForest;
  int num_textons = 64;  ///< k-means clusters, 2..256
  PixelFeatureOptions features;
  int texton_images = 40;       ///< training images (evenly spread) sampled for k-means
  int texton_samples = 60000;   ///< filter-response vectors clustered
  int pixels_per_image = 2000;  ///< labelled training pixels drawn per image
  /// Each training image also trains as its mirror image (left and right traffic, kerbs and
  /// buildings on either side); doubles the training pixels.
  bool mirror = true;
  /// Sample weights are frequency^-class_balance: 0 = none (best global accuracy), 1 = every
  /// class weighs the same in training (best class-average recall). The network's loss
  /// weights are (median frequency / frequency)^class_balance.
  double class_balance = 0.5;
  uint32_t seed = 1;
  ForestOptions forest;
  NetworkOptions network;  ///< the kNetwork kind's; the options above it are the forest's

  /// Throws semap::Error explaining the first unusable option.
  void Check() const;
  nlohmann::json ToJson() const;
};

/// One labelled training image. `labels` (CV_8UC1, same size) holds class ids of the label set
/// or its void id (ignored).
struct TrainingImage {
  cv::Mat image;  ///< BGR CV_8UC3 or grey CV_8UC1
  cv::Mat labels;
  std::optional<DepthCues> depth;
  std::string source;  ///< names the image in errors
};

/// Throws semap::Error naming the image when it is not 8-bit BGR or grey, its labels are not
/// CV_8UC1 of its size, or a label id is neither a class of `labels` nor its void id.
void CheckTrainingImage(const TrainingImage& t, const LabelSet& labels);

/// Training images loaded on demand (possibly from several threads at once), so that a training
/// set never has to fit in memory as images.
struct TrainingSet {
  int size = 0;
  std::function<TrainingImage(int index)> load;
};

class SegmentationModel {
 public:
  static constexpr uint32_t kForestFileVersion = 2;
  static constexpr uint32_t kNetworkFileVersion = 3;

  /// A forest: learns textons, then the forest. Every image must have depth cues or none must
  /// (throws semap::Error otherwise, or for a label image of another size or with ids outside
  /// `labels`). Progress stages "textons", "features" (one unit per image) and "forest".
  /// A network (options.kind): Network::Train, on images without depth cues.
  static SegmentationModel Train(const TrainingSet& images, const LabelSet& labels,
                                 const SegmentationOptions& options, Progress& progress);

  /// Reads a model file; throws semap::Error naming it when it is not a Semap segmentation
  /// model, of another version, truncated or corrupt.
  static SegmentationModel Load(const std::filesystem::path& path);
  /// Writes the model atomically.
  void Save(const std::filesystem::path& path) const;

  UnaryKind kind() const { return network_ ? UnaryKind::kNetwork : UnaryKind::kForest; }
  const std::string& label_set() const { return label_set_; }
  const std::vector<std::string>& class_names() const { return class_names_; }
  int num_classes() const { return static_cast<int>(class_names_.size()); }
  bool uses_depth() const { return uses_depth_; }
  const PixelFeatureOptions& features() const { return features_; }
  const TextonDictionary& textons() const { return textons_; }
  const Forest& forest() const { return forest_; }
  /// The network of a kNetwork model, else null.
  const Network* network() const { return network_ ? &*network_ : nullptr; }
  /// Options and training statistics as recorded in the file, and the command that made it.
  const nlohmann::json& info() const { return info_; }
  /// Records the command line that trained the model (saved with it).
  void RecordCommand(const std::string& command) { info_["command"] = command; }

  /// Class-weighted Potts costs for the image CRF (ImageCrfOptions::boundary_costs) from the
  /// class frequencies of the training samples: lambda_c = min(1, (K f_c)^exponent) for K
  /// classes, so the classes rarer than average (poles, signs, pedestrians) have cheaper
  /// boundaries. A class without samples gets 1. Empty (plain Potts) for exponent 0 or a model
  /// without training statistics.
  std::vector<float> BoundaryCosts(double exponent) const;

  /// Throws semap::Error naming `source` when `labels` is not the label set the model was
  /// trained on (by name and class names).
  void CheckLabelSet(const LabelSet& labels, const std::string& source) const;

 private:
  std::string label_set_;
  std::vector<std::string> class_names_;
  bool uses_depth_ = false;
  PixelFeatureOptions features_;
  TextonDictionary textons_;
  Forest forest_;
  std::optional<Network> network_;
  nlohmann::json info_;
};

/// Per-pixel class probabilities of `image` (same size). The forest is evaluated on every
/// `stride`-th pixel of every `stride`-th row and the probabilities interpolated bilinearly in
/// between (stride 1: every pixel); rows run in parallel with OpenMP. A network runs at its own
/// scale and ignores `stride`. `depth` is required when the model uses depth cues and ignored
/// otherwise.
ClassScores Classify(const SegmentationModel& model, const cv::Mat& image,
                     const DepthCues* depth = nullptr, int stride = 2);

}  // namespace semap
