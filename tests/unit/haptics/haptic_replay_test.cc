// The 1 kHz replay of a server-rate force (bench/hvss_bench/haptic_replay.h), on which Table III
// and sleeping's force error are measured: the raw signal is the zero-order hold of the server
// steps, and map + smooth lowers the Eq. 2 roughness of a difference between two runs (what
// hvss-bench sleep holds against the smoothing level).

#include "bench/hvss_bench/haptic_replay.h"

#include "common/haptics/force_variance.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

namespace hvss::bench {
namespace {

constexpr double kPeriod = 0.004;  // 250 Hz server, 4 ticks per step at 1 kHz

struct Series {
  std::vector<double> times;
  std::vector<Eigen::Vector3d> forces;
};

// A press: |F| ramps up to 0.6 N over 1 s in z, with a one-step pulse of `pulse` N at step 100.
Series press(double pulse) {
  Series s;
  for (int k = 0; k < 250; ++k) {
    s.times.push_back((k + 1) * kPeriod);
    s.forces.emplace_back(0, 0, 0.6 * (k + 1) / 250.0 + (k == 100 ? pulse : 0.0));
  }
  return s;
}

TEST(HapticReplay, RawIsTheZeroOrderHoldOfTheServerSteps) {
  const Series s = press(0);
  const HapticSignals h = replay_at_haptic_rate(s.times, s.forces, kPeriod, 1.0, {});
  ASSERT_EQ(h.raw.size(), 1000u);
  ASSERT_EQ(h.smoothed.size(), 1000u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_TRUE(h.raw[i].isZero()) << "tick " << i;
  for (std::size_t i = 3; i < h.raw.size(); ++i) {
    const std::size_t step = (i + 1) / 4 - 1;  // the last step ended by tick i + 1
    EXPECT_EQ(h.raw[i], s.forces[step]) << "tick " << i;
  }
}

TEST(HapticReplay, MapAndSmoothLowerTheRoughnessOfADifferenceBetweenRuns) {
  const Series a = press(0), b = press(0.02);
  const HapticSignals ha = replay_at_haptic_rate(a.times, a.forces, kPeriod, 1.0, {});
  const HapticSignals hb = replay_at_haptic_rate(b.times, b.forces, kPeriod, 1.0, {});
  std::vector<Eigen::Vector3d> raw(ha.raw.size()), smoothed(ha.raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i) {
    raw[i] = hb.raw[i] - ha.raw[i];
    smoothed[i] = hb.smoothed[i] - ha.smoothed[i];
  }
  const double raw_eq2 = haptics::force_variance(raw).z();
  const double smoothed_eq2 = haptics::force_variance(smoothed).z();
  // The raw pulse is two jumps of 20 mN: 2 (0.02)^2 / 1000.
  EXPECT_NEAR(raw_eq2, 2 * 0.02 * 0.02 / 1000, 1e-12);
  EXPECT_GT(smoothed_eq2, 0);  // the pulse reaches the device, ramped
  EXPECT_LT(smoothed_eq2, raw_eq2 / 10);
}

TEST(HapticReplay, RejectsTimesAndForcesOfDifferentLength) {
  const Series s = press(0);
  const std::vector<double> short_times(s.times.begin(), s.times.end() - 1);
  EXPECT_THROW(replay_at_haptic_rate(short_times, s.forces, kPeriod, 1.0, {}),
               std::invalid_argument);
}

}  // namespace
}  // namespace hvss::bench
