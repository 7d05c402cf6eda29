#pragma once
// Order statistics for timing reports (median, p99): nearest-rank on a copy, so callers keep
// their samples in time order.

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

namespace hvss::stats {

// q in [0, 1]; returns 0 for no samples.
inline double percentile(std::span<const double> samples, double q) {
  if (samples.empty()) return 0;
  std::vector<double> sorted(samples.begin(), samples.end());
  const auto rank =
      static_cast<std::size_t>(std::clamp(std::ceil(q * static_cast<double>(sorted.size())) - 1,
                                          0.0, static_cast<double>(sorted.size() - 1)));
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(rank),
                   sorted.end());
  return sorted[rank];
}

}  // namespace hvss::stats
