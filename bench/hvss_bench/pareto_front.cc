#include "bench/hvss_bench/pareto_front.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hvss::bench {

std::vector<bool> pareto_front(std::span<const std::pair<double, double>> points) {
  std::vector<bool> on(points.size(), false);
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (std::isfinite(points[i].first) && std::isfinite(points[i].second)) order.push_back(i);
  }
  // By cost, then error: a point is on the front when its error is below that of every point of
  // lower cost; ties in both are kept together.
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return points[a] < points[b]; });
  double best = std::numeric_limits<double>::infinity();  // lowest error at a strictly lower cost
  for (std::size_t k = 0; k < order.size();) {
    // The points of one cost: only those with that cost's lowest error can be on the front.
    std::size_t end = k;
    while (end < order.size() && points[order[end]].first == points[order[k]].first) ++end;
    const double lowest = points[order[k]].second;
    if (lowest < best) {
      for (std::size_t j = k; j < end && points[order[j]].second == lowest; ++j)
        on[order[j]] = true;
      best = lowest;
    }
    k = end;
  }
  return on;
}

}  // namespace hvss::bench
