#include <algorithm>
#include <vector>

#include "core/error.h"
#include "segmentation/segmentation_model.h"

namespace semap {

ClassScores Classify(const SegmentationModel& model, const cv::Mat& image, const DepthCues* depth,
                     int stride, const NetworkInference& inference) {
  if (stride < 1 || stride > 16) throw Error("classify: stride must be in 1..16");
  if (image.empty() || (image.type() != CV_8UC3 && image.type() != CV_8UC1)) {
    throw Error("classify: image must be a non-empty 8-bit BGR or grey image");
  }
  if (const Network* network = model.network()) return network->Predict(image, inference);
  if (model.uses_depth() && depth == nullptr) {
    throw Error(
        "classify: the model was trained with depth cues; give depth (stereo or ground "
        "truth) for every image");
  }
  const FeatureStack f = ComputeFeatures(image, model.textons(), model.features(),
                                         model.uses_depth() ? depth : nullptr, stride);
  const int nc = model.num_classes();
  const int gw = (f.width - 1) / stride + 1;
  const int gh = (f.height - 1) / stride + 1;
  std::vector<float> grid = model.forest().PredictGrid(f, stride);

  ClassScores scores(f.width, f.height, nc);
  if (stride == 1) {
    scores.p = std::move(grid);
    return scores;
  }
  // Bilinear interpolation between the grid samples; past the last sample the edge is held.
  const float inv = 1.0F / static_cast<float>(stride);
#pragma omp parallel for schedule(static)
  for (int y = 0; y < f.height; ++y) {
    const int y0 = std::min(y / stride, gh - 1), y1 = std::min(y0 + 1, gh - 1);
    const float wy = static_cast<float>(y - y0 * stride) * inv;
    for (int x = 0; x < f.width; ++x) {
      const int x0 = std::min(x / stride, gw - 1), x1 = std::min(x0 + 1, gw - 1);
      const float wx = static_cast<float>(x - x0 * stride) * inv;
      const float w00 = (1 - wx) * (1 - wy), w01 = wx * (1 - wy), w10 = (1 - wx) * wy,
                  w11 = wx * wy;
      const float* p00 = grid.data() + (static_cast<std::size_t>(y0) * gw + x0) * nc;
      const float* p01 = grid.data() + (static_cast<std::size_t>(y0) * gw + x1) * nc;
      const float* p10 = grid.data() + (static_cast<std::size_t>(y1) * gw + x0) * nc;
      const float* p11 = grid.data() + (static_cast<std::size_t>(y1) * gw + x1) * nc;
      float* out = scores.pixel(x, y).data();
      for (int c = 0; c < nc; ++c) {
        out[c] = w00 * p00[c] + w01 * p01[c] + w10 * p10[c] + w11 * p11[c];
      }
    }
  }
  return scores;
}

}  // namespace semap
