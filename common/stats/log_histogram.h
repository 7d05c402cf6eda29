#pragma once
// Fixed-size histogram of positive timings with log-spaced bins, for the medians and p99 the
// programs report over a whole session. Keeping every sample would grow with the session length
// (or, capped, describe only its first minutes); here memory is fixed at construction, add() never
// allocates, and a quantile is within the bin's relative resolution of the nearest-rank percentile
// of the same samples (stats::percentile).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

namespace hvss::stats {

class LogHistogram {
 public:
  // Bins cover [lowest, highest) with edges lowest·(1+resolution)^i; values below lowest (and
  // zero or negative ones, e.g. a wake-up before its deadline) fall in an underflow bin, values
  // at or above highest in an overflow bin. The defaults span 0.1 µs .. 1000 s at 1 % (~2300
  // bins, 18 KB) when the unit is µs.
  explicit LogHistogram(double lowest = 0.1, double highest = 1e9, double resolution = 0.01)
      : lowest_(lowest), log_ratio_(std::log1p(resolution)) {
    if (!(lowest > 0) || !(highest > lowest) || !(resolution > 0))
      throw std::invalid_argument("LogHistogram: need 0 < lowest < highest and resolution > 0");
    const auto bins = static_cast<std::size_t>(std::ceil(std::log(highest / lowest) / log_ratio_));
    counts_.assign(bins + 2, 0);  // + underflow, overflow
  }

  // Non-finite values are not timings: they are ignored (and not counted).
  void add(double v) {
    if (!std::isfinite(v)) return;
    ++counts_[bin(v)];
    ++count_;
    min_ = std::min(min_, v);
    max_ = std::max(max_, v);
  }

  uint64_t count() const { return count_; }
  double min() const { return count_ == 0 ? 0 : min_; }
  double max() const { return count_ == 0 ? 0 : max_; }

  // Nearest-rank quantile, q in [0, 1]; 0 for no samples. The value is the geometric centre of
  // the bin holding that rank, clamped to the observed [min, max]; the lowest and highest ranks
  // are the exact min and max (so is any quantile of samples that are all equal).
  double quantile(double q) const {
    if (count_ == 0) return 0;
    const double n = static_cast<double>(count_);
    const auto rank = static_cast<uint64_t>(std::clamp(std::ceil(q * n) - 1, 0.0, n - 1));
    if (rank == 0) return min_;
    if (rank == count_ - 1) return max_;
    uint64_t seen = 0;
    for (std::size_t i = 0; i < counts_.size(); ++i) {
      seen += counts_[i];
      if (seen > rank) return std::clamp(centre(i), min_, max_);
    }
    return max_;
  }

 private:
  std::size_t bin(double v) const {
    if (!(v >= lowest_)) return 0;
    const double i = std::floor(std::log(v / lowest_) / log_ratio_);
    return static_cast<std::size_t>(std::min(i + 1, static_cast<double>(counts_.size() - 1)));
  }
  double centre(std::size_t i) const {
    if (i == 0) return min_;                   // underflow: only the observed minimum is known
    if (i == counts_.size() - 1) return max_;  // overflow: likewise the maximum
    return lowest_ * std::exp((static_cast<double>(i - 1) + 0.5) * log_ratio_);
  }

  double lowest_, log_ratio_;
  std::vector<uint64_t> counts_;
  uint64_t count_ = 0;
  double min_ = std::numeric_limits<double>::infinity();
  double max_ = -std::numeric_limits<double>::infinity();
};

}  // namespace hvss::stats
