#include "odometry/features.h"

#include <algorithm>
#include <cmath>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace semap {
namespace {

// ORB needs a 31x31 patch (plus a margin for the rotated pattern); keep corners away from it.
constexpr int kBorder = 20;

std::vector<cv::KeyPoint> BucketedFast(const cv::Mat& image, const FeatureOptions& options) {
  std::vector<cv::KeyPoint> corners;
  cv::FAST(image, corners, options.fast_threshold, /*nonmaxSuppression=*/true);
  const int cols = (image.cols + options.bucket_size_px - 1) / options.bucket_size_px;
  const int rows = (image.rows + options.bucket_size_px - 1) / options.bucket_size_px;
  std::vector<std::vector<cv::KeyPoint>> buckets(static_cast<size_t>(cols) * rows);
  for (const cv::KeyPoint& k : corners) {
    if (k.pt.x < kBorder || k.pt.y < kBorder || k.pt.x >= image.cols - kBorder ||
        k.pt.y >= image.rows - kBorder) {
      continue;
    }
    const int bx = static_cast<int>(k.pt.x) / options.bucket_size_px;
    const int by = static_cast<int>(k.pt.y) / options.bucket_size_px;
    buckets[by * cols + bx].push_back(k);
  }
  std::vector<cv::KeyPoint> kept;
  for (auto& bucket : buckets) {
    const size_t n = std::min<size_t>(bucket.size(), options.per_bucket);
    std::partial_sort(
        bucket.begin(), bucket.begin() + n, bucket.end(),
        [](const cv::KeyPoint& a, const cv::KeyPoint& b) { return a.response > b.response; });
    kept.insert(kept.end(), bucket.begin(), bucket.begin() + n);
  }
  return kept;
}

// Sum of absolute differences between the window around (u, v) in `left` and around
// (u - d, v) in `right`, integer positions.
int Sad(const cv::Mat& left, const cv::Mat& right, int u, int v, int d, int r) {
  int sum = 0;
  for (int dy = -r; dy <= r; ++dy) {
    const uint8_t* a = left.ptr<uint8_t>(v + dy) + u - r;
    const uint8_t* b = right.ptr<uint8_t>(v + dy) + u - d - r;
    for (int dx = 0; dx <= 2 * r; ++dx) sum += std::abs(a[dx] - b[dx]);
  }
  return sum;
}

// Sub-pixel right column of the left pixel (u, v) by SAD along the row and a parabola through
// the best cost and its neighbours; < 0 when ambiguous or out of range.
float MatchAlongRow(const cv::Mat& left, const cv::Mat& right, float u, float v,
                    const FeatureOptions& options) {
  const int r = options.stereo_window;
  const int ui = static_cast<int>(std::lround(u));
  const int vi = static_cast<int>(std::lround(v));
  if (vi - r < 0 || vi + r >= left.rows || ui + r >= left.cols) return -1;
  const int max_d = std::min(options.max_disparity_px, ui - r);
  if (max_d < 2) return -1;
  std::vector<int> cost(max_d + 1);
  int best = 0;
  for (int d = 0; d <= max_d; ++d) {
    cost[d] = Sad(left, right, ui, vi, d, r);
    if (cost[d] < cost[best]) best = d;
  }
  int second = std::numeric_limits<int>::max();
  for (int d = 0; d <= max_d; ++d) {
    if (std::abs(d - best) > 1) second = std::min(second, cost[d]);
  }
  if (cost[best] > options.stereo_uniqueness * second) return -1;
  if (best == 0 || best == max_d) return -1;
  // Equiangular line fit, the unbiased sub-pixel estimator for SAD costs (Shimizu & Okutomi
  // 2005); a parabola suits SSD and pulls SAD estimates towards integers.
  const double c0 = cost[best - 1], c1 = cost[best], c2 = cost[best + 1];
  const double rise = std::max(c0, c2) - c1;
  const double offset = rise > 0 ? 0.5 * (c0 - c2) / rise : 0.0;
  // The window was centred on the rounded pixel; its disparity carries over to the sub-pixel
  // feature position. (A Gauss-Newton refinement of the patch was measured: no gain over this.)
  const double disparity = best + std::clamp(offset, -0.5, 0.5);
  if (disparity < options.min_disparity_px) return -1;
  return static_cast<float>(u - disparity);
}

float Bilinear(const cv::Mat& image, float x, float y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const float fx = x - x0, fy = y - y0;
  const uint8_t* r0 = image.ptr<uint8_t>(y0) + x0;
  const uint8_t* r1 = image.ptr<uint8_t>(y0 + 1) + x0;
  return (1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]);
}

}  // namespace

void FeatureOptions::Check() const {
  if (fast_threshold <= 0 || bucket_size_px < 8 || per_bucket < 1 || max_disparity_px < 8 ||
      stereo_window < 1 || !(stereo_uniqueness > 0 && stereo_uniqueness <= 1)) {
    throw Error(
        "feature options: need fast_threshold > 0, bucket_size_px >= 8, per_bucket >= 1, "
        "max_disparity_px >= 8, stereo_window >= 1, 0 < stereo_uniqueness <= 1");
  }
}

StereoFeatures DetectStereoFeatures(const cv::Mat& left, const cv::Mat& right,
                                    const FeatureOptions& options) {
  SEMAP_CHECK(left.type() == CV_8UC1 && right.type() == CV_8UC1 && left.size() == right.size());
  std::vector<cv::KeyPoint> keypoints = BucketedFast(left, options);
  StereoFeatures out;
  if (keypoints.empty()) return out;
  std::vector<cv::Point2f> points;
  cv::KeyPoint::convert(keypoints, points);
  cv::cornerSubPix(left, points, cv::Size(3, 3), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 10, 0.01));
  for (size_t i = 0; i < keypoints.size(); ++i) {
    // cornerSubPix may wander on weak corners: keep the detection then.
    if (cv::norm(points[i] - keypoints[i].pt) < 1.5) keypoints[i].pt = points[i];
    keypoints[i].angle = 0;  // upright descriptors: road scenes barely roll between frames
  }
  static thread_local cv::Ptr<cv::ORB> orb = cv::ORB::create();
  orb->compute(left, keypoints, out.descriptors);
  out.features.reserve(keypoints.size());
  for (const cv::KeyPoint& k : keypoints) {
    StereoFeature f;
    f.u = k.pt.x;
    f.v = k.pt.y;
    f.response = k.response;
    f.u_right = MatchAlongRow(left, right, f.u, f.v, options);
    out.features.push_back(f);
  }
  return out;
}

double PatchNcc(const cv::Mat& a, float ua, float va, const cv::Mat& b, float ub, float vb, int r) {
  if (ua - r < 0 || va - r < 0 || ua + r + 1 >= a.cols || va + r + 1 >= a.rows) return -1;
  if (ub - r < 0 || vb - r < 0 || ub + r + 1 >= b.cols || vb + r + 1 >= b.rows) return -1;
  double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
  const int n = (2 * r + 1) * (2 * r + 1);
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const double x = Bilinear(a, ua + dx, va + dy), y = Bilinear(b, ub + dx, vb + dy);
      sa += x, sb += y, saa += x * x, sbb += y * y, sab += x * y;
    }
  }
  const double cov = sab - sa * sb / n;
  const double var = (saa - sa * sa / n) * (sbb - sb * sb / n);
  return var > 1e-9 ? cov / std::sqrt(var) : -1;
}

}  // namespace semap
