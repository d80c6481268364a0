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
#include "segmentation/image_crf.h"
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

/// The exponent of the class-weighted Potts costs (SegmentationModel::BoundaryCosts) when neither
/// the command line nor the model's fitted CRF gives one. Chosen on the inner pairs of the CamVid
/// by-drive folds (docs/results.md).
inline constexpr double kDefaultClassWeighting = 1.5;
/// The largest class weighting an option or a fitted CRF may give.
inline constexpr double kMaxClassWeighting = 8;
/// Throws semap::Error "<context>: the class weighting must be in [0, 8]" unless it is.
void CheckClassWeighting(double class_weighting, const std::string& context);

/// The image CRF's parameters chosen for one model's scores, saved in its file (`semap set-crf`;
/// scripts/crf_by_drive.py chooses them on the model's own training drives). `semap crf --model`,
/// `semap label` and `semap run`'s labels stage take each of them that the command line does not
/// give from the model, when the CRF has the terms they were fitted with.
struct ModelCrf {
  bool pn = true;  ///< fitted for Potts + Robust P^N (false: for the pairwise CRF alone)
  double theta_p = ImageCrfOptions{}.theta_p;
  double theta_v = ImageCrfOptions{}.theta_v;
  double pn_theta_p = ImageCrfOptions{}.pn_theta_p;
  double pn_theta_v = ImageCrfOptions{}.pn_theta_v;
  double pn_truncation = ImageCrfOptions{}.pn_truncation;
  double class_weighting = kDefaultClassWeighting;
  std::string fitted_on;  ///< how they were chosen, in words
  std::string command;    ///< the command line that wrote them

  /// Throws semap::Error explaining the first unusable value.
  void Check() const;
  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("pn", self.pn);
    v("theta_p", self.theta_p);
    v("theta_v", self.theta_v);
    v("pn_theta_p", self.pn_theta_p);
    v("pn_theta_v", self.pn_theta_v);
    v("pn_truncation", self.pn_truncation);
    v("class_weighting", self.class_weighting);
    v("fitted_on", self.fitted_on);
    v("command", self.command);
  }
};

/// The image CRF parameters a ModelCrf holds, by their command-line name (`--theta-p`...); the
/// class weighting, which is not an ImageCrfOptions field, is ModelCrf::class_weighting.
struct FittedCrfParameter {
  const char* option;
  float ImageCrfOptions::*options_field;
  double ModelCrf::*model_field;
};
inline constexpr std::array<FittedCrfParameter, 5> kFittedCrfParameters{{
    {"theta-p", &ImageCrfOptions::theta_p, &ModelCrf::theta_p},
    {"theta-v", &ImageCrfOptions::theta_v, &ModelCrf::theta_v},
    {"pn-theta-p", &ImageCrfOptions::pn_theta_p, &ModelCrf::pn_theta_p},
    {"pn-theta-v", &ImageCrfOptions::pn_theta_v, &ModelCrf::pn_theta_v},
    {"pn-truncation", &ImageCrfOptions::pn_truncation, &ModelCrf::pn_truncation},
}};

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
  /// The CRF parameters fitted for this model's scores, if any have been saved with it.
  const std::optional<ModelCrf>& crf() const { return crf_; }
  /// Replaces them (checked; nullopt removes them).
  void SetCrf(std::optional<ModelCrf> crf);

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
  std::optional<ModelCrf> crf_;
};

/// Per-pixel class probabilities of `image` (same size). The forest is evaluated on every
/// `stride`-th pixel of every `stride`-th row and the probabilities interpolated bilinearly in
/// between (stride 1: every pixel); rows run in parallel with OpenMP. A network runs at its own
/// scale and ignores `stride`, with `inference`'s test-time augmentation (the forest ignores it).
/// `depth` is required when the model uses depth cues and ignored otherwise.
ClassScores Classify(const SegmentationModel& model, const cv::Mat& image,
                     const DepthCues* depth = nullptr, int stride = 2,
                     const NetworkInference& inference = {});

}  // namespace semap
