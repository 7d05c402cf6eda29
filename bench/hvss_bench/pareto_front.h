#pragma once
// The Pareto front of a set of (cost, error) points, both to be minimised: a point is on the front
// when no other point is at least as good in both and strictly better in one. Points with a NaN
// or infinite coordinate are never on the front (and dominate nothing).

#include <span>
#include <utility>
#include <vector>

namespace hvss::bench {

// on_front[i] for points[i]. Equal points are all on the front (none strictly better). O(n log n).
std::vector<bool> pareto_front(std::span<const std::pair<double, double>> points);

}  // namespace hvss::bench
