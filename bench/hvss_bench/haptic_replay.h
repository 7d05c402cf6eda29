#pragma once
// A server-rate force signal as the device would see it at the haptic rate, with no network
// latency: the server's force held between its steps (zero-order hold), then mapped (Eq. 1,
// corrected, commonForce estimated online as the client does), then mapped + smoothed
// (Algorithm II, one increment per tick, restarted at each server update). Table III
// (table3.h) and the force error of region sleeping (sleep_region.h) are measured on it.

#include <Eigen/Core>

#include <span>
#include <vector>

namespace hvss::bench {

struct HapticReplayOptions {
  double haptic_rate_hz = 1000;
  double force_threshold = 2.0;  // N, the paper's map range
  int smooth_steps = 64;         // Algorithm II stepAmount (ticks)
};

struct HapticSignals {
  std::vector<Eigen::Vector3d> raw, mapped, smoothed;
};

// forces[k] is the result of the server step that ended at times[k] (s, increasing; steps of
// `period` s); the replay runs from one tick to `duration` (s). Throws std::invalid_argument if
// the spans differ in length.
HapticSignals replay_at_haptic_rate(std::span<const double> times,
                                    std::span<const Eigen::Vector3d> forces, double period,
                                    double duration, const HapticReplayOptions& options);

}  // namespace hvss::bench
