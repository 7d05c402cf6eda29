#include "bench/hvss_bench/haptic_replay.h"

#include "common/haptics/common_force_estimator.h"
#include "common/haptics/force_map.h"
#include "common/haptics/force_smoother.h"

#include <stdexcept>

namespace hvss::bench {

HapticSignals replay_at_haptic_rate(std::span<const double> times,
                                    std::span<const Eigen::Vector3d> forces, double period,
                                    double duration, const HapticReplayOptions& o) {
  if (times.size() != forces.size()) {
    throw std::invalid_argument("haptic replay: one time per force sample is needed");
  }
  HapticSignals s;
  haptics::CommonForceEstimator common;
  haptics::ForceMap map(haptics::ForceMapConfig{.force_threshold = o.force_threshold});
  haptics::ForceSmoother smoother(o.smooth_steps);
  const double tick = 1.0 / o.haptic_rate_hz;
  std::size_t delivered = 0;  // server results the client has received so far
  Eigen::Vector3d mapped = Eigen::Vector3d::Zero();
  for (double t = tick; t <= duration + 1e-12; t += tick) {
    // Results of the steps that ended by t have arrived (no network latency here).
    while (delivered < forces.size() && times[delivered] <= t + 1e-12) {
      const Eigen::Vector3d& f = forces[delivered];
      common.add(f, period);
      map.set_common_force(common.common_force());
      mapped = map.apply(f);
      smoother.submit(mapped);
      ++delivered;
    }
    s.raw.push_back(delivered > 0 ? forces[delivered - 1] : Eigen::Vector3d::Zero());
    s.mapped.push_back(mapped);
    s.smoothed.push_back(smoother.tick());
  }
  return s;
}

}  // namespace hvss::bench
