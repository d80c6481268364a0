#include "segmentation/features.h"

#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace semap {
namespace {

constexpr float kPi = 3.14159265F;
// The x derivative of Gaussian sigma 2 in the filter bank's order; the y derivative follows.
constexpr int kGradientX = 13;

cv::Mat Blur(const cv::Mat& src, double sigma) {
  cv::Mat dst;
  cv::GaussianBlur(src, dst, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT);
  return dst;
}

// 3D point of pixel (x, y) or false when its depth is unknown.
bool PointAt(const cv::Mat& depth, const PinholeCamera& cam, int x, int y, cv::Vec3f& p) {
  const float z = depth.at<float>(y, x);
  if (!(z > 0) || !std::isfinite(z)) return false;
  p = {static_cast<float>((x - cam.cx) / cam.fx * z), static_cast<float>((y - cam.cy) / cam.fy * z),
       z};
  return true;
}

// PixelFeatureOptions::normalise on Lab planes (L in 0..100).
void NormalisePhotometry(std::vector<cv::Mat>& lab) {
  constexpr int kBins = 512;
  std::vector<int> hist(kBins, 0);
  const cv::Mat& l = lab[0];
  for (int y = 0; y < l.rows; ++y) {
    const float* p = l.ptr<float>(y);
    for (int x = 0; x < l.cols; ++x) {
      ++hist[std::clamp(static_cast<int>(p[x] * (kBins / 100.0F)), 0, kBins - 1)];
    }
  }
  const int64_t target = static_cast<int64_t>(0.97 * static_cast<double>(l.total()));
  int64_t seen = 0;
  int bin = 0;
  while (bin < kBins - 1 && (seen += hist[bin]) < target) ++bin;
  // The scale is bounded so that a black frame is not stretched into noise.
  const double p97 = std::max(10.0, (bin + 1) * (100.0 / kBins));
  lab[0].convertTo(lab[0], CV_32F, 100.0 / p97);
  cv::min(lab[0], 100.0, lab[0]);
  for (int c = 1; c < 3; ++c) lab[c] -= cv::mean(lab[c])[0];
}

}  // namespace

cv::Mat ComputeDepthCues(const DepthCues& cues, cv::Size image_size) {
  const cv::Mat& depth = cues.depth_m;
  if (depth.size() != image_size || depth.type() != CV_32FC1) {
    throw Error("depth cues: depth map of " + std::to_string(depth.cols) + "x" +
                std::to_string(depth.rows) + " (type " + std::to_string(depth.type()) +
                ") does not match the " + std::to_string(image_size.width) + "x" +
                std::to_string(image_size.height) + " image (CV_32FC1 expected)");
  }
  if (!(cues.camera.fx > 0) || !(cues.camera.fy > 0)) {
    throw Error("depth cues: camera intrinsics are not set");
  }
  // Normals from central differences this many pixels apart: wide enough to smooth stereo
  // noise, narrow enough to keep kerbs.
  constexpr int kStep = 2;
  cv::Mat out(image_size, CV_32FC3, cv::Scalar::all(0));
  for (int y = 0; y < depth.rows; ++y) {
    for (int x = 0; x < depth.cols; ++x) {
      cv::Vec3f p;
      if (!PointAt(depth, cues.camera, x, y, p)) continue;
      cv::Vec3f& o = out.at<cv::Vec3f>(y, x);
      o[0] = std::min(p[2], 80.0F);
      o[1] = std::clamp(static_cast<float>(cues.camera_height_m) - p[1], -5.0F, 20.0F);
      cv::Vec3f l, r, u, d;
      if (x >= kStep && x + kStep < depth.cols && y >= kStep && y + kStep < depth.rows &&
          PointAt(depth, cues.camera, x - kStep, y, l) &&
          PointAt(depth, cues.camera, x + kStep, y, r) &&
          PointAt(depth, cues.camera, x, y - kStep, u) &&
          PointAt(depth, cues.camera, x, y + kStep, d)) {
        const cv::Vec3f n = (r - l).cross(d - u);
        const float len = static_cast<float>(cv::norm(n));
        if (len > 0) o[2] = std::abs(n[1]) / len;
      }
    }
  }
  return out;
}

cv::Mat ComputeFilterResponses(const cv::Mat& image, bool normalise) {
  SEMAP_CHECK(image.type() == CV_8UC3 || image.type() == CV_8UC1) << "type " << image.type();
  cv::Mat bgr;
  if (image.channels() == 1) {
    cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  } else {
    bgr = image;
  }
  cv::Mat bgr_f, lab;
  bgr.convertTo(bgr_f, CV_32F, 1.0 / 255.0);
  cv::cvtColor(bgr_f, lab, cv::COLOR_BGR2Lab);
  std::vector<cv::Mat> lab_planes;
  cv::split(lab, lab_planes);
  if (normalise) NormalisePhotometry(lab_planes);

  std::vector<cv::Mat> out;
  out.reserve(kNumFilters);
  cv::Mat l_blur[4];  // L blurred with sigma 1, 2, 4, 8
  const double sigmas[4] = {1, 2, 4, 8};
  for (int s = 0; s < 3; ++s) {
    for (int c = 0; c < 3; ++c) {
      cv::Mat b = Blur(lab_planes[c], sigmas[s]);
      if (c == 0) l_blur[s] = b;
      out.push_back(b);
    }
  }
  l_blur[3] = Blur(lab_planes[0], sigmas[3]);
  for (int s = 0; s < 4; ++s) {
    // Scale-normalised (sigma^2) so that the four scales have comparable ranges.
    cv::Mat log;
    cv::Laplacian(l_blur[s], log, CV_32F, 1, sigmas[s] * sigmas[s], 0, cv::BORDER_REFLECT);
    out.push_back(log);
  }
  for (int s = 1; s <= 2; ++s) {
    for (int axis = 0; axis < 2; ++axis) {
      cv::Mat d;
      cv::Sobel(l_blur[s], d, CV_32F, axis == 0 ? 1 : 0, axis == 0 ? 0 : 1, 1, sigmas[s] * 0.5, 0,
                cv::BORDER_REFLECT);
      out.push_back(d);
    }
  }
  SEMAP_CHECK(static_cast<int>(out.size()) == kNumFilters);
  cv::Mat merged;
  cv::merge(out, merged);
  return merged;
}

TextonDictionary::TextonDictionary(std::vector<float> mean, std::vector<float> inv_std,
                                   std::vector<float> centres)
    : mean_(std::move(mean)), inv_std_(std::move(inv_std)), centres_(std::move(centres)) {
  SEMAP_CHECK(mean_.size() == kNumFilters && inv_std_.size() == kNumFilters);
  SEMAP_CHECK(!centres_.empty() && centres_.size() % kNumFilters == 0 && size() <= 256);
}

TextonDictionary TextonDictionary::Learn(const cv::Mat& samples, int k, uint32_t seed) {
  SEMAP_CHECK(samples.type() == CV_32FC1 && samples.cols == kNumFilters);
  if (samples.rows < k) {
    throw Error("texton learning: " + std::to_string(samples.rows) +
                " filter samples are fewer than the " + std::to_string(k) + " textons");
  }
  std::vector<float> mean(kNumFilters), inv_std(kNumFilters);
  cv::Mat whitened(samples.size(), CV_32F);
  for (int d = 0; d < kNumFilters; ++d) {
    cv::Scalar m, s;
    cv::meanStdDev(samples.col(d), m, s);
    mean[d] = static_cast<float>(m[0]);
    inv_std[d] = s[0] > 1e-6 ? static_cast<float>(1.0 / s[0]) : 1.0F;
    whitened.col(d) = (samples.col(d) - m[0]) * inv_std[d];
  }
  cv::theRNG() = cv::RNG(seed);
  cv::Mat labels, centres;
  cv::kmeans(whitened, k, labels,
             cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 20, 1e-3), 1,
             cv::KMEANS_PP_CENTERS, centres);
  std::vector<float> c(centres.begin<float>(), centres.end<float>());
  return TextonDictionary(std::move(mean), std::move(inv_std), std::move(c));
}

// The nearest-centre search is most of the feature time; AVX2 halves it where the CPU has it.
__attribute__((target_clones("avx2", "default"))) cv::Mat TextonDictionary::Assign(
    const cv::Mat& responses) const {
  SEMAP_CHECK(responses.type() == CV_32FC(kNumFilters));
  const int k = size();
  // |x - c|^2 = |x|^2 - 2 x.c + |c|^2; |x|^2 is the same for every centre. Centres transposed so
  // that the inner loop over centres vectorises.
  std::vector<float> ct(static_cast<std::size_t>(kNumFilters) * k), cn(k, 0.0F);
  for (int j = 0; j < k; ++j) {
    for (int d = 0; d < kNumFilters; ++d) {
      const float v = centres_[j * kNumFilters + d];
      ct[d * k + j] = -2.0F * v;
      cn[j] += v * v;
    }
  }
  cv::Mat out(responses.size(), CV_8UC1);
  std::vector<float> acc(k);
  for (int y = 0; y < responses.rows; ++y) {
    const float* r = responses.ptr<float>(y);
    uint8_t* o = out.ptr<uint8_t>(y);
    for (int x = 0; x < responses.cols; ++x, r += kNumFilters) {
      std::copy(cn.begin(), cn.end(), acc.begin());
      for (int d = 0; d < kNumFilters; ++d) {
        const float xd = (r[d] - mean_[d]) * inv_std_[d];
        const float* row = ct.data() + d * k;
        for (int j = 0; j < k; ++j) acc[j] += xd * row[j];
      }
      int best = 0;
      for (int j = 1; j < k; ++j) {
        if (acc[j] < acc[best]) best = j;
      }
      o[x] = static_cast<uint8_t>(best);
    }
  }
  return out;
}

FeatureStack ComputeFeatures(const cv::Mat& image, const TextonDictionary& textons,
                             const PixelFeatureOptions& options, const DepthCues* depth,
                             int point_stride) {
  const int cell_px = options.cell_px;
  const int bins = options.orientation_bins;
  SEMAP_CHECK(cell_px >= 1 && textons.size() > 0 && point_stride >= 1 && bins >= 0);
  const cv::Mat responses = ComputeFilterResponses(image, options.normalise);
  const cv::Mat texton_ids = textons.Assign(responses);
  cv::Mat cues;
  if (depth != nullptr) cues = ComputeDepthCues(*depth, image.size());

  FeatureStack f;
  f.width = image.cols;
  f.height = image.rows;
  f.point_channels = kNumPointChannelsNoDepth + (depth != nullptr ? kNumDepthCues : 0);
  f.point_stride = point_stride;
  f.point_w = (f.width - 1) / point_stride + 1;
  const int point_h = (f.height - 1) / point_stride + 1;
  f.point.resize(static_cast<std::size_t>(f.point_w) * point_h * f.point_channels);
  const float inv_w = 1.0F / static_cast<float>(f.width);
  const float inv_h = 1.0F / static_cast<float>(f.height);

  ContextIntegrals& ctx = f.context;
  ctx.cell_px = cell_px;
  ctx.grid_w = (f.width + cell_px - 1) / cell_px;
  ctx.grid_h = (f.height + cell_px - 1) / cell_px;
  ctx.channels = NumContextChannels(textons.size(), options, depth != nullptr);
  const int k = textons.size();
  const std::size_t cells = static_cast<std::size_t>(ctx.grid_w) * ctx.grid_h;
  // Per-cell sums, channel-planar, then divided by the cell's pixel count (edge cells are
  // partial).
  std::vector<float> cell_sum(cells * ctx.channels, 0.0F);
  std::vector<int> cell_count(cells, 0);

  for (int y = 0; y < f.height; ++y) {
    const float* r = responses.ptr<float>(y);
    const uint8_t* t = texton_ids.ptr<uint8_t>(y);
    const cv::Vec3f* cue = depth != nullptr ? cues.ptr<cv::Vec3f>(y) : nullptr;
    const bool point_row = y % point_stride == 0;
    const int cy = y / cell_px;
    for (int x = 0; x < f.width; ++x, r += kNumFilters) {
      if (point_row && x % point_stride == 0) {
        float* p = f.point.data() +
                   (static_cast<std::size_t>(y / point_stride) * f.point_w + x / point_stride) *
                       f.point_channels;
        std::copy(r, r + kNumFilters, p);
        p[kPointLocationX] = static_cast<float>(x) * inv_w;
        p[kPointLocationY] = static_cast<float>(y) * inv_h;
        if (cue != nullptr) {
          for (int c = 0; c < kNumDepthCues; ++c) p[kNumPointChannelsNoDepth + c] = cue[x][c];
        }
      }
      const std::size_t cell = static_cast<std::size_t>(cy) * ctx.grid_w + x / cell_px;
      ++cell_count[cell];
      cell_sum[t[x] * cells + cell] += 1.0F;
      for (int c = 0; c < 3; ++c) cell_sum[(k + c) * cells + cell] += r[c];
      if (bins > 0) {
        const float gx = r[kGradientX], gy = r[kGradientX + 1];
        // Unsigned orientation in [0, pi): the bin of atan2 folded onto the upper half plane.
        float angle = std::atan2(gy, gx);
        if (angle < 0) angle += kPi;
        const int bin = std::min(static_cast<int>(angle * (bins / kPi)), bins - 1);
        cell_sum[(k + 3 + bin) * cells + cell] += std::sqrt(gx * gx + gy * gy);
      }
      if (cue != nullptr) {
        for (int c = 0; c < kNumDepthCues; ++c) {
          cell_sum[(k + 3 + bins + c) * cells + cell] += cue[x][c];
        }
      }
    }
  }

  const int stride = ctx.grid_w + 1;
  ctx.sums.assign(static_cast<std::size_t>(ctx.channels) * stride * (ctx.grid_h + 1), 0.0F);
  for (int c = 0; c < ctx.channels; ++c) {
    float* s = ctx.sums.data() + static_cast<std::size_t>(c) * stride * (ctx.grid_h + 1);
    const float* cs = cell_sum.data() + c * cells;
    for (int gy = 0; gy < ctx.grid_h; ++gy) {
      float row = 0;
      for (int gx = 0; gx < ctx.grid_w; ++gx) {
        const std::size_t cell = static_cast<std::size_t>(gy) * ctx.grid_w + gx;
        row += cs[cell] / static_cast<float>(cell_count[cell]);
        s[(gy + 1) * stride + gx + 1] = s[gy * stride + gx + 1] + row;
      }
    }
  }
  return f;
}

}  // namespace semap
