#include "eval/histogram.h"

#include <cmath>

#include "core/error.h"

namespace semap {

Histogram::Histogram(double max_value, int bins)
    : max_value_(max_value), bin_width_(max_value / bins), bins_(bins + 1, 0) {
  SEMAP_CHECK(max_value > 0 && bins > 0);
}

void Histogram::Add(double value) {
  const int last = static_cast<int>(bins_.size()) - 1;
  int bin = value >= max_value_ ? last : static_cast<int>(std::max(0.0, value) / bin_width_);
  bins_[std::min(bin, last)]++;
  ++count_;
}

void Histogram::Merge(const Histogram& other) {
  SEMAP_CHECK(other.bins_.size() == bins_.size() && other.max_value_ == max_value_);
  for (size_t i = 0; i < bins_.size(); ++i) bins_[i] += other.bins_[i];
  count_ += other.count_;
}

double Histogram::Quantile(double q) const {
  if (count_ == 0) return 0;
  const auto target = static_cast<int64_t>(std::ceil(q * static_cast<double>(count_)));
  int64_t seen = 0;
  for (size_t i = 0; i + 1 < bins_.size(); ++i) {
    seen += bins_[i];
    if (seen >= std::max<int64_t>(target, 1)) return (i + 1) * bin_width_;
  }
  return max_value_;
}

}  // namespace semap
