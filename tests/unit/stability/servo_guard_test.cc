// The watchdog and the passivity guard inside the servo tick (client/servo/servo_loop.h): the
// order scale -> passivity -> safety, the fade when the server goes silent, no extrapolation, and
// the trace fields (model age, watchdog scale, energy, damping).
#include "client/device/replay_device.h"
#include "client/device/simulated_phantom.h"
#include "client/servo/servo_loop.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

namespace {

using hvss::servo::Feedback;
using hvss::servo::ServoConfig;
using hvss::servo::ServoLoop;

constexpr std::int64_t kMs = 1'000'000;
constexpr double kFloorY = -0.020;

Feedback floor_feedback(std::uint64_t seq, std::int64_t command_time_ns) {
  Feedback fb;
  fb.seq = seq;
  fb.command_seq = seq;
  fb.command_device_time_ns = command_time_ns;
  fb.model = hvss::render::plane_model({0, kFloorY, 0}, {0, 1, 0}, 1500);
  return fb;
}

ServoConfig guarded() {
  ServoConfig c;
  c.map_enabled = false;
  c.watchdog_enabled = true;
  c.passivity_enabled = true;
  return c;
}

double smoothstep(double p) {
  p = std::clamp(p, 0.0, 1.0);
  return p * p * (3 - 2 * p);
}

TEST(ServoGuard, ForceRampsInHoldsAndFadesOutWhenTheServerGoesSilent) {
  hvss::device::ReplayTrace trace;  // the device held 2 mm into the floor: 3 N
  trace.time = {0.0, 100.0};
  trace.position = {Eigen::Vector3d(0, kFloorY - 0.002, 0), Eigen::Vector3d(0, kFloorY - 0.002, 0)};
  hvss::device::ReplayDevice device(trace, 1e-3);
  ServoLoop loop(device, guarded());
  double peak = 0;
  for (int k = 0; k < 700; ++k) {
    const std::int64_t now = k * kMs;
    if (k < 400 && k % 2 == 0) loop.feedback_input().publish(floor_feedback(k + 1, now - 10 * kMs));
    const auto& row = loop.tick(now);
    peak = std::max(peak, row.device[1]);
    // The device force is the local model's force times the watchdog's smoothstep ramp over
    // 75 ms from the first packet (map off, the port does no work, the rate limit of 1 N/ms is
    // never reached: 3 N * 1.5 / 75 ms). (The model itself approaches 3 N through its own
    // cross-fade, restarted by every packet.)
    if (k <= 100) {
      EXPECT_NEAR(row.watchdog_scale, smoothstep(k / 75.0), 1e-12) << k;
      EXPECT_NEAR(row.device[1], row.response[1] * smoothstep(k / 75.0), 1e-9) << k;
    }
    if (k >= 100 && k < 405) {
      EXPECT_EQ(row.watchdog_scale, 1.0) << k;
      EXPECT_NEAR(row.device[1], row.response[1], 1e-9) << k;
    }
    if (k == 399) {
      EXPECT_NEAR(row.device[1], 3.0, 1e-9);
    }
    // Last packet at 398 ms: stale after 404 ms, zero at 479 ms.
    if (k >= 405 && k <= 479) {
      EXPECT_NEAR(row.watchdog_scale, smoothstep(1 - (k - 404) / 75.0), 1e-9) << k;
      EXPECT_NEAR(row.device[1], 3.0 * row.watchdog_scale, 1e-9) << k;
    }
    if (k >= 479) {
      EXPECT_EQ(row.device[1], 0.0) << k;
    }
    if (k < 400 && k % 2 == 0) {
      EXPECT_NEAR(row.model_age_ms, 10.0, 1e-9);
    }
    EXPECT_EQ(row.damping_ns_m, 0.0);  // held still: the port does no work
  }
  EXPECT_LE(peak, 3.0 + 1e-9);  // never more than the model's force: no extrapolation
  EXPECT_EQ(loop.watchdog().timeouts(), 1u);
}

// Found by the server kill test's question (tests/faults): once the watchdog has faded out, the
// device force is exactly zero even when the passivity observer still holds an energy deficit
// from the lost session -- the controller must not turn that deficit into damping in free space
// (a drag with no world behind it), nor carry it into the next server's first contact.
TEST(ServoGuard, NoDampingAfterTheFadeAndFreshBooksOnReconnect) {
  // The device starts 2 mm inside the floor (nothing booked: it did not move in) and rises by
  // 1 mm while the wall pushes it out: the port gives back energy it never got, E < 0, faster
  // than the capped damping (80 N s/m at 2 cm/s: 0.03 W against 0.06 .. 0.045 W) can dissipate,
  // and the device stops there, so the deficit stays. The server goes silent; once the force
  // has faded out the device moves sideways (where the lost server's wall was).
  hvss::device::ReplayTrace trace;
  trace.time = {0.0, 0.2, 0.25, 0.4, 1.2};
  trace.position = {Eigen::Vector3d(0, kFloorY - 0.002, 0), Eigen::Vector3d(0, kFloorY - 0.002, 0),
                    Eigen::Vector3d(0, kFloorY - 0.001, 0), Eigen::Vector3d(0, kFloorY - 0.001, 0),
                    Eigen::Vector3d(0.04, kFloorY - 0.001, 0)};
  hvss::device::ReplayDevice device(trace, 1e-3);
  ServoLoop loop(device, guarded());
  double energy_at_silence = 0;
  for (int k = 0; k < 1100; ++k) {
    const std::int64_t now = k * kMs;
    if (k < 300 && k % 2 == 0) loop.feedback_input().publish(floor_feedback(k + 1, now));
    const auto& row = loop.tick(now);
    if (k == 300) energy_at_silence = loop.passivity().energy();
    // Last packet at 298 ms: faded out by 298 + 12 + 75 ms, before the sideways motion.
    if (k >= 390) {
      EXPECT_EQ(row.watchdog_scale, 0.0) << k;
      EXPECT_EQ(row.device[0], 0.0) << k;
      EXPECT_EQ(row.device[1], 0.0) << k;
      EXPECT_EQ(row.damping_ns_m, 0.0) << k;
    }
  }
  EXPECT_LT(energy_at_silence, 0) << "the scenario did not leave a deficit: it tests nothing";
  // A new server: the books start from zero with the new contact.
  EXPECT_EQ(loop.passivity().energy(), 0.0);
  loop.feedback_input().publish(floor_feedback(5000, 1100 * kMs));
  loop.tick(1100 * kMs);
  EXPECT_GT(loop.watchdog().scale(), 0.0);
}

TEST(ServoGuard, StiffWallWithTheGuardOnSettlesAtTheSameEquilibrium) {
  // The #4 wall test with both guards on: the wall is passive, the guard must not soften it.
  auto path = [](double t) {
    const double s = std::clamp(t / 0.3, 0.0, 1.0);
    return Eigen::Vector3d(0, (kFloorY - 0.010) * s * s * s * (10 - 15 * s + 6 * s * s), 0);
  };
  hvss::device::SimulatedPhantom sim({}, path);
  ServoLoop loop(sim, guarded());
  double min_energy = 0;
  for (int k = 0; k < 4000; ++k) {
    if (k % 2 == 0) loop.feedback_input().publish(floor_feedback(k + 1, k * kMs));
    const auto& row = loop.tick(k * kMs);
    min_energy = std::min(min_energy, row.energy_j);
  }
  const double pen = kFloorY - sim.true_position().y();
  EXPECT_NEAR(pen, 0.010 * 450 / 1950, 0.2e-3);  // hand spring 450 N/m against 1500 N/m
  EXPECT_GE(min_energy, -1e-4);
  EXPECT_LE(loop.peak_device_force(), 7.9 + 1e-12);
}

}  // namespace
