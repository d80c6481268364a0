#include "eval/depth_metrics.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace semap {
namespace {

double Pct(int64_t part, int64_t whole) { return whole > 0 ? 100.0 * part / whole : 0.0; }

}  // namespace

nlohmann::json DisparityMetrics::ToJson() const {
  return {{"known_pixels", known},
          {"density_pct", density_pct},
          {"bad_2_pct", bad_2_pct},
          {"bad_4_pct", bad_4_pct},
          {"bad_2_valid_pct", bad_2_valid_pct},
          {"bad_4_valid_pct", bad_4_valid_pct},
          {"bad_0_5_valid_pct", bad_0_5_valid_pct},
          {"bad_1_valid_pct", bad_1_valid_pct},
          {"median_abs_error_px", median_abs_error_px},
          {"mae_px", mae_px}};
}

void DisparityEvaluator::Add(const cv::Mat& estimate, const cv::Mat& truth) {
  SEMAP_CHECK(estimate.type() == CV_32FC1 && truth.type() == CV_32FC1);
  SEMAP_CHECK(estimate.size() == truth.size());
  for (int r = 0; r < truth.rows; ++r) {
    const float* e = estimate.ptr<float>(r);
    const float* t = truth.ptr<float>(r);
    for (int c = 0; c < truth.cols; ++c) {
      if (!std::isfinite(t[c]) || t[c] <= 0) continue;
      ++known_;
      if (!std::isfinite(e[c]) || e[c] < 0) {
        ++bad2_, ++bad4_;
        continue;
      }
      ++estimated_;
      const double error = std::abs(e[c] - t[c]);
      abs_error_sum_ += error;
      abs_error_.Add(error);
      if (error > 0.5) ++bad_half_valid_;
      if (error > 1) ++bad1_valid_;
      if (error > 2) ++bad2_, ++bad2_valid_;
      if (error > 4) ++bad4_, ++bad4_valid_;
    }
  }
}

DisparityMetrics DisparityEvaluator::Result() const {
  DisparityMetrics m;
  m.known = known_;
  m.estimated = estimated_;
  m.density_pct = Pct(estimated_, known_);
  m.bad_2_pct = Pct(bad2_, known_);
  m.bad_4_pct = Pct(bad4_, known_);
  m.bad_2_valid_pct = Pct(bad2_valid_, estimated_);
  m.bad_4_valid_pct = Pct(bad4_valid_, estimated_);
  m.bad_0_5_valid_pct = Pct(bad_half_valid_, estimated_);
  m.bad_1_valid_pct = Pct(bad1_valid_, estimated_);
  m.median_abs_error_px = abs_error_.Quantile(0.5);
  m.mae_px = estimated_ > 0 ? abs_error_sum_ / estimated_ : 0.0;
  return m;
}

nlohmann::json DepthBandMetrics::ToJson() const {
  return {{"min_m", min_m},
          {"max_m", std::isfinite(max_m) ? nlohmann::json(max_m) : nlohmann::json("inf")},
          {"pixels", pixels},
          {"density_pct", density_pct},
          {"mean_abs_error_m", mean_abs_error_m},
          {"median_rel_error_pct", median_rel_error_pct},
          {"p90_rel_error_pct", p90_rel_error_pct},
          {"bad_pct", bad_pct}};
}

DepthEvaluator::DepthEvaluator(std::vector<double> band_edges_m, double baseline_focal,
                               double bad_threshold_px)
    : edges_(std::move(band_edges_m)),
      baseline_focal_(baseline_focal),
      bad_threshold_px_(bad_threshold_px) {
  SEMAP_CHECK(edges_.size() >= 2);
  for (size_t i = 1; i < edges_.size(); ++i) SEMAP_CHECK(edges_[i] > edges_[i - 1]);
  bands_.resize(edges_.size() - 1);
}

void DepthEvaluator::Add(const cv::Mat& estimate_m, const cv::Mat& truth_m) {
  SEMAP_CHECK(estimate_m.type() == CV_32FC1 && truth_m.type() == CV_32FC1);
  SEMAP_CHECK(estimate_m.size() == truth_m.size());
  for (int r = 0; r < truth_m.rows; ++r) {
    const float* e = estimate_m.ptr<float>(r);
    const float* t = truth_m.ptr<float>(r);
    for (int c = 0; c < truth_m.cols; ++c) {
      const double truth = t[c];
      if (!(truth > 0) || !std::isfinite(truth)) continue;
      auto it = std::upper_bound(edges_.begin(), edges_.end(), truth);
      if (it == edges_.begin() || it == edges_.end()) continue;
      Band& band = bands_[it - edges_.begin() - 1];
      ++band.pixels;
      const double estimate = e[c];
      if (!(estimate > 0) || !std::isfinite(estimate)) continue;
      ++band.valid;
      const double error = std::abs(estimate - truth);
      band.abs_error_sum += error;
      band.relative.Add(error / truth);
      if (baseline_focal_ > 0 &&
          std::abs(baseline_focal_ / estimate - baseline_focal_ / truth) > bad_threshold_px_) {
        ++band.bad;
      }
    }
  }
}

DepthBandMetrics DepthEvaluator::Summarise(const Band& band, double min_m, double max_m) const {
  DepthBandMetrics m;
  m.min_m = min_m;
  m.max_m = max_m;
  m.pixels = band.pixels;
  m.valid = band.valid;
  m.density_pct = Pct(band.valid, band.pixels);
  m.mean_abs_error_m = band.valid > 0 ? band.abs_error_sum / band.valid : 0.0;
  m.median_rel_error_pct = 100 * band.relative.Quantile(0.5);
  m.p90_rel_error_pct = 100 * band.relative.Quantile(0.9);
  m.bad_pct = Pct(band.bad, band.valid);
  return m;
}

std::vector<DepthBandMetrics> DepthEvaluator::Bands() const {
  std::vector<DepthBandMetrics> out;
  for (size_t i = 0; i < bands_.size(); ++i)
    out.push_back(Summarise(bands_[i], edges_[i], edges_[i + 1]));
  return out;
}

DepthBandMetrics DepthEvaluator::Overall() const {
  Band all;
  for (const Band& b : bands_) {
    all.pixels += b.pixels;
    all.valid += b.valid;
    all.bad += b.bad;
    all.abs_error_sum += b.abs_error_sum;
    all.relative.Merge(b.relative);
  }
  return Summarise(all, edges_.front(), edges_.back());
}

}  // namespace semap
