#pragma once

#include <cstdint>
#include <vector>

namespace semap {

/// Fixed-width bins over [0, max_value) plus an overflow bin; quantiles to within one bin width
/// without storing the samples (accumulating over hundreds of frames stays small).
class Histogram {
 public:
  Histogram(double max_value, int bins);
  void Add(double value);
  void Merge(const Histogram& other);
  int64_t count() const { return count_; }
  /// The q-quantile (0 <= q <= 1), the upper edge of the bin that holds it; max_value when it
  /// falls in the overflow bin; 0 when empty.
  double Quantile(double q) const;

 private:
  double max_value_;
  double bin_width_;
  std::vector<int64_t> bins_;  ///< last bin = overflow
  int64_t count_ = 0;
};

}  // namespace semap
