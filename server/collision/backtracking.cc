#include "server/collision/backtracking.h"

#include <cmath>

namespace hvss::collision {

BacktrackResult backtrack(const Eigen::Vector3d& last_free, const Eigen::Vector3d& colliding,
                          const std::function<bool(const Eigen::Vector3d&)>& is_inside,
                          int step_amount, double epsilon) {
  const Eigen::Vector3d move_dir = last_free - colliding;  // points back along the motion
  // Positions are colliding + s * moveDir: s = 0 is `colliding`, s = 1 is `last_free`. Partial sums
  // of +-1/2^k are exact in binary, so s carries no rounding of its own.
  const auto at = [&](double s) -> Eigen::Vector3d {
    return s == 1.0 ? last_free : Eigen::Vector3d(colliding + s * move_dir);
  };

  // The bisection bracket Algorithm I walks without naming it: `lo` is the last tested inside
  // parameter, `hi` the last tested outside one (last_free, s = 1, until something else is
  // tested outside). currentPos is always the midpoint of [lo, hi].
  double lo = 0.0;
  double hi = 1.0;
  bool hi_tested = false;

  // ---- Algorithm I, as printed (Fig. 2) ----
  double current = 0.0;      // currentPos <- colliding
  int step = 1;              // step <- 1
  double time_factor = 1.0;  // timeFactor <- 1
  int iterations = 0;
  while (step < step_amount && time_factor > epsilon) {
    const bool in = is_inside(at(current));  // if IsInside(point) inside <- 1 else inside <- -1
    if (iterations == 0 && !in) {
      // Precondition broken: the position said to collide is free. Stepping forward past it (what
      // the printed loop would do) could move the tool beyond where the user put it.
      return {colliding, 1, true};
    }
    if (in) {
      lo = current;
    } else {
      hi = current;
      hi_tested = true;
    }
    const double inside = in ? 1.0 : -1.0;
    time_factor = std::ldexp(1.0, -step);  // timeFactor <- 1 / 2^step
    current += inside * time_factor;       // currentPos += inside * timeFactor * moveDir
    ++step;                                // step <- step + 1
    ++iterations;
  }
  // ---- end of Algorithm I: the paper returns at(current), untested ----

  // Test the paper's answer once: if it is outside it is the result (error <= 2^-n), otherwise
  // the bracket's outside end is (also within 2^-n of the contact).
  if (is_inside(at(current))) {
    lo = current;
  } else {
    if (iterations == 0) return {colliding, 0, true};  // step_amount <= 1 and colliding is free
    hi = current;
    hi_tested = true;
  }

  if (!hi_tested && is_inside(last_free)) {
    // Everything tested, last_free included, is inside: there is no known free position.
    return {last_free, iterations, false};
  }
  return {at(hi), iterations, (hi - lo) <= epsilon};
}

}  // namespace hvss::collision
