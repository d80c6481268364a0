#pragma once
// The learned unary: a small fully convolutional network (about 1 M parameters at width 32),
// trained from scratch on the CPU with libtorch. A 3-stage encoder down to 1/8 resolution, four
// dilated context layers (dilation 2 to 16), and a 2-step bilinear decoder with skip
// connections; every 3x3 convolution is followed by batch normalisation and a ReLU. Each image
// is resized by `scale` (in labelling, times each test-time scale) and normalised per channel
// (mean 0, standard deviation 1) before the network. libtorch stays behind fcn_torch.h: this header
// pulls in no torch header.

#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "core/label_set.h"
#include "core/progress.h"
#include "io/class_scores.h"

namespace semap {

struct TrainingSet;
namespace fcn {
class Net;
}

struct NetworkOptions {
  int width = 32;      ///< channels of the first stage (then 2x and 4x), 4..128
  double scale = 0.5;  ///< images are resized by this before the network, (0, 1]
  /// Optimiser steps, a cosine learning-rate schedule over them: about 0.35 s each at the
  /// default sizes on 2 cores (CamVid 480x360 images: 18 minutes).
  int steps = 3000;
  double max_minutes = 120;  ///< training stops after this long even before `steps`
  int batch = 8;             ///< images per step
  int crop_width = 240;      ///< training crop, network pixels (smaller images are not padded)
  int crop_height = 180;
  double learning_rate = 2e-3;  ///< AdamW's initial rate
  double weight_decay = 1e-4;
  /// Photometric jitter of each training crop, for drives under other light: a random gamma
  /// exp(U(-p, p) ln 2) and per-channel gammas within a quarter of that, a saturation factor
  /// 1 + U(-p, p), and Gaussian noise of standard deviation U(0, 10 p) grey levels. 0 = none; in
  /// [0, 0.9]. Gains and offsets need no jitter: the network normalises each image per channel.
  /// 0.5 (the only value tried against none): used in all three CamVid folds, it raised the
  /// pooled leave-one-drive-out scores, though not in every fold (docs/results.md, "Why P = 0.5
  /// is the default").
  double photometric = 0.5;

  /// Throws semap::Error explaining the first unusable option.
  void Check() const;
  nlohmann::json ToJson() const;
};

/// Test-time augmentation, in labelling only: the network's probabilities averaged over the
/// image resized by each of `scales` (relative to the network's own scale). The default was
/// chosen by drive on CamVid (docs/results.md, "Test-time scales"); {1} is one pass.
struct NetworkInference {
  std::vector<double> scales{0.75, 1.0, 1.25};  ///< each in [0.25, 2]; at least one

  /// Throws semap::Error explaining the first unusable option.
  void Check() const;
  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("scales", self.scales);
  }
};

/// What the network's training shares with the forest's (SegmentationOptions).
struct NetworkTraining {
  NetworkOptions network;
  /// Class weights (median frequency / frequency)^class_balance, at most 10 before the power.
  /// 1 against 0.5 on CamVid by drive: 2.5 points less global accuracy, 3.5 more class average
  /// (docs/results.md, "Class weights in training").
  double class_balance = 0.5;
  bool mirror = true;  ///< random horizontal flips
  uint32_t seed = 1;
};

class Network {
 public:
  /// Trains on `set` (images without depth cues; label ids of `labels` or its void id).
  /// Progress stages "images" (loading, one unit per image) and "network" (one unit per
  /// step). `statistics` receives the training figures recorded in the model file: images,
  /// steps, seconds, the mean loss of the first and last 100 steps (or halves), per-class labelled
  /// pixels
  /// ("class_samples", as the forest's), the class weights, and why training stopped.
  static Network Train(const TrainingSet& set, const LabelSet& labels,
                       const NetworkTraining& options, Progress& progress,
                       nlohmann::json& statistics);

  /// A network of this architecture with the given parameters (Parameters()' order). Throws
  /// semap::Error naming `source` when their number does not fit the architecture or one is
  /// not finite.
  Network(int width, int num_classes, double scale, const std::vector<float>& parameters,
          const std::string& source);

  int width() const { return width_; }
  int num_classes() const { return num_classes_; }
  double scale() const { return scale_; }
  /// Every weight and batch-normalisation statistic, flat, in the architecture's order.
  std::vector<float> Parameters() const;
  /// Number of parameters of the architecture (what Parameters() returns).
  static int64_t NumParameters(int width, int num_classes);

  /// Per-pixel class probabilities of `image` (8-bit BGR or grey), at its own size: the
  /// network's scores are upsampled bilinearly, then a softmax per pixel; the mean over
  /// `inference`'s scales. Safe to call from several threads.
  ClassScores Predict(const cv::Mat& image, const NetworkInference& inference = {}) const;

 private:
  Network(int width, int num_classes, double scale);
  int width_ = 0, num_classes_ = 0;
  double scale_ = 0;
  std::shared_ptr<fcn::Net> net_;
};

}  // namespace semap
