#pragma once
// The libtorch side of the network unary (network.h). It is compiled as C++17: libtorch 1.13's
// headers do not compile as C++20 with clang 14 and libstdc++ 12 (the sanitize preset), so only
// standard types cross this header. network.cc is its only user.

#include <cstdint>
#include <memory>
#include <vector>

namespace semap::fcn {

/// The architecture of network.h with its weights, in libtorch.
class Net {
 public:
  Net(int width, int num_classes);

  /// Every weight and batch-normalisation statistic, flat, in the architecture's order.
  std::vector<float> Parameters() const;
  /// Sets them from Parameters()' layout; `values` must have NumParameters() entries.
  void SetParameters(const std::vector<float>& values);
  int64_t NumParameters() const;

  /// Class probabilities (out_height x out_width x classes, pixel-major) of an 8-bit BGR image
  /// (height x width x 3, contiguous): the scores upsampled bilinearly, then a softmax.
  /// Safe to call from several threads.
  void Predict(const uint8_t* bgr, int height, int width, int out_height, int out_width,
               float* out) const;

  /// Seeds libtorch's generator, which draws a new Net's initial weights.
  static void Seed(uint32_t seed);
  /// Starts training with AdamW; the loss is cross-entropy weighted by `class_weights`.
  void BeginTraining(const std::vector<float>& class_weights, double learning_rate,
                     double weight_decay);
  /// One optimiser step at `learning_rate` on n images (n x height x width x 3, BGR) and their
  /// labels (n x height x width class ids, `ignored` where void); returns the loss.
  double Step(const uint8_t* bgr, const uint8_t* labels, uint8_t ignored, int n, int height,
              int width, double learning_rate);
  /// Back to labelling: batch normalisation from its running statistics.
  void EndTraining();

  /// Threads libtorch uses (OpenMP's count: OMP_NUM_THREADS, else every logical core).
  static int Threads();

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace semap::fcn
