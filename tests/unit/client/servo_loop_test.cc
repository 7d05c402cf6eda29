#include "client/servo/servo_loop.h"
#include "client/device/replay_device.h"
#include "client/device/simulated_phantom.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

namespace {

using hvss::device::SimulatedPhantom;
using hvss::device::SimulatedPhantomConfig;
using hvss::render::plane_model;
using hvss::servo::Feedback;
using hvss::servo::ServoConfig;
using hvss::servo::ServoLoop;

constexpr std::int64_t kTickNs = 1'000'000;
constexpr double kFloorY = -0.020;
constexpr double kWallStiffness = 1500.0;  // 1.5 N/mm

double min_jerk(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10 - 15 * s + 6 * s * s);
}

// The hand pushes from y = 0 to `depth` (below the floor at -20 mm) in `ramp` seconds, then holds.
hvss::device::TargetPath press(double depth, double ramp) {
  return [=](double t) { return Eigen::Vector3d(0, depth * min_jerk(t / ramp), 0); };
}

Feedback floor_feedback(std::uint64_t seq, double stiffness = kWallStiffness) {
  Feedback fb;
  fb.seq = seq;
  fb.model = plane_model({0, kFloorY, 0}, {0, 1, 0}, stiffness);
  return fb;
}

struct WallRun {
  std::vector<double> y;       // true device position, m, per tick
  std::vector<double> force;   // |device force|, N, per tick
  std::vector<double> energy;  // J: kinetic + wall spring, per tick
  double peak_force = 0;
};

// Renders the floor through the full tick pipeline for `seconds` with the simulated hand.
WallRun run_wall(const SimulatedPhantomConfig& device_config, ServoConfig servo,
                 hvss::device::TargetPath path, double seconds, double stiffness) {
  SimulatedPhantom sim(device_config, std::move(path));
  ServoLoop loop(sim, servo);
  loop.feedback_input().publish(floor_feedback(1, stiffness));
  WallRun out;
  const int ticks = static_cast<int>(seconds * 1000);
  for (int k = 0; k < ticks; ++k) {
    const auto& row = loop.tick(k * kTickNs);
    const double pen = std::max(0.0, kFloorY - sim.true_position().y());
    out.y.push_back(sim.true_position().y());
    out.force.push_back(Eigen::Vector3d(row.device[0], row.device[1], row.device[2]).norm());
    out.energy.push_back(sim.kinetic_energy() + 0.5 * stiffness * pen * pen);
  }
  out.peak_force = loop.peak_device_force();
  return out;
}

// Peak-to-peak of y over [from, to) s.
double swing(const WallRun& r, double from, double to) {
  const auto a = r.y.begin() + static_cast<long>(from * 1000);
  const auto b = r.y.begin() + static_cast<long>(to * 1000);
  const auto [lo, hi] = std::minmax_element(a, b);
  return *hi - *lo;
}

ServoConfig unmapped() {
  ServoConfig c;
  c.map_enabled = false;  // the wall's 1.5 N/mm reaches the device as is
  return c;
}

TEST(ServoLoop, FreeSpaceWithoutFeedbackRendersNothingAndTheHandTracks) {
  SimulatedPhantom sim({}, press(-0.030, 1.0));
  ServoLoop loop(sim, {});
  double worst = 0;
  for (int k = 0; k < 2000; ++k) {
    const auto& row = loop.tick(k * kTickNs);
    ASSERT_EQ(row.device[0] + row.device[1] + row.device[2], 0.0);
    EXPECT_EQ(row.feedback_seq, 0u);
    EXPECT_EQ(row.feedback_age_ms, -1.0);
    worst = std::max(worst, (sim.true_position() - sim.target_position()).norm());
  }
  EXPECT_LT(worst, 2e-3);  // 30 mm in 1 s (peak 56 mm/s) with the default hand
}

TEST(ServoLoop, StiffWallIsStableAndHoldsTheExpectedPenetration) {
  // Pressing 10 mm below the floor at up to 0.19 m/s.
  const auto r = run_wall({}, unmapped(), press(kFloorY - 0.010, 0.3), 4.0, kWallStiffness);
  EXPECT_LE(r.peak_force, 7.9 + 1e-12);
  // Equilibrium of hand spring and wall: 450 (10 mm - p) = 1500 p -> p = 2.31 mm, 3.46 N.
  const double pen = kFloorY - r.y.back();
  EXPECT_NEAR(pen, 0.010 * 450 / 1950, 0.2e-3);
  EXPECT_NEAR(r.force.back(), 1500 * pen, 0.05);
  // No growing oscillation: each 250 ms window swings no more than the one before (plus one
  // encoder count), and the last second is still.
  for (double t = 0.75; t + 0.5 <= 4.0; t += 0.25)
    EXPECT_LE(swing(r, t + 0.25, t + 0.5), swing(r, t, t + 0.25) + 0.03e-3) << t;
  EXPECT_LT(swing(r, 3.0, 4.0), 0.02e-3);
  // Energy in the contact is bounded by what the hand put in on the way down.
  const double early = *std::max_element(r.energy.begin(), r.energy.begin() + 1000);
  const double late = *std::max_element(r.energy.begin() + 3000, r.energy.end());
  EXPECT_LE(late, early * 1.01);
}

TEST(ServoLoop, FastImpactOnTheWallNeverExceedsThePeakForce) {
  // 20 mm below the floor in 50 ms (peak 0.75 m/s): the hand alone would push 9 N.
  const auto r = run_wall({}, unmapped(), press(kFloorY - 0.020, 0.05), 3.0, kWallStiffness);
  EXPECT_LE(r.peak_force, 7.9 + 1e-12);
  EXPECT_GT(r.peak_force, 5.0);
  // Settled after the bounce. (From ~1.3 s on, 6.9 N exceeds the thermal budget and the device
  // derates to 1.75 N: the tool sinks further, as a real overheated device lets it.)
  EXPECT_LT(swing(r, 0.6, 1.2), 0.05e-3);
}

TEST(ServoLoop, WallIsStableThroughTheDefaultMapToo) {
  const auto r = run_wall({}, ServoConfig{}, press(kFloorY - 0.010, 0.3), 4.0, kWallStiffness);
  EXPECT_LE(r.peak_force, 2.0);  // the map's forceThreshold
  // The adaptive commonForce follows the contact force itself, and |F| = c maps to
  // (2/pi) atan(1/4) T = 0.156 T = 0.31 N: the map's compression, not a loss of contact.
  EXPECT_GT(r.force.back(), 0.25);
  EXPECT_LT(swing(r, 3.0, 4.0), 0.05e-3);
}

TEST(ServoLoop, AWallBeyondTheStabilityLimitChattersSoTheStabilityTestCanFail) {
  // Negative control: the sampled wall (one tick of delay) injects energy ~K T / 2 per unit
  // velocity; the default hand's damping b = 15 N s/m absorbs it up to about 2 b / T = 30 N/mm
  // (Colgate's passivity bound). At 40 N/mm the same loop must visibly chatter. The thermal limit
  // is lifted here so the chatter is not masked by derating.
  SimulatedPhantomConfig cool;
  cool.continuous_force = cool.peak_force;
  // The client's own stiffness limit (client/render/stiffness_limit.h) is off here: it would
  // render the 40 N/mm model at the device's 2.35 N/mm (checked below).
  ServoConfig unlimited = unmapped();
  unlimited.limit_rendered_stiffness = false;
  const auto stable = run_wall(cool, unlimited, press(kFloorY - 0.010, 0.3), 2.0, kWallStiffness);
  const auto chatter = run_wall(cool, unlimited, press(kFloorY - 0.010, 0.3), 2.0, 40000.0);
  EXPECT_LT(swing(stable, 1.0, 2.0), 0.05e-3);
  EXPECT_GT(swing(chatter, 1.0, 2.0), 0.2e-3);
  EXPECT_GT(swing(chatter, 1.0, 2.0), 10 * swing(stable, 1.0, 2.0));
  const auto limited = run_wall(cool, unmapped(), press(kFloorY - 0.010, 0.3), 2.0, 40000.0);
  EXPECT_LT(swing(limited, 1.0, 2.0), 0.05e-3);
}

// A device held still at `y` (a replay of a constant position).
std::unique_ptr<hvss::device::ReplayDevice> held_at(double y) {
  hvss::device::ReplayTrace trace;
  trace.time = {0.0, 100.0};
  trace.position = {Eigen::Vector3d(0, y, 0), Eigen::Vector3d(0, y, 0)};
  return std::make_unique<hvss::device::ReplayDevice>(trace, 1e-3);
}

TEST(ServoLoop, NonFiniteFeedbackGivesZeroForceAtOnce) {
  auto device = held_at(kFloorY - 0.002);
  ServoLoop loop(*device, unmapped());
  loop.feedback_input().publish(floor_feedback(1));
  for (int k = 0; k < 100; ++k) loop.tick(k * kTickNs);
  ASSERT_NEAR(loop.tick(100 * kTickNs).device[1], 3.0, 1e-9);  // 2 mm into 1.5 N/mm
  auto bad = floor_feedback(2);
  bad.model.reference_force[1] = NAN;
  loop.feedback_input().publish(bad);
  const auto& row = loop.tick(101 * kTickNs);
  EXPECT_EQ(row.device[0], 0.0);
  EXPECT_EQ(row.device[1], 0.0);
  EXPECT_EQ(row.device[2], 0.0);
  EXPECT_EQ(loop.rejected_feedback(), 1u);
  // ... and stays at zero while the bad packet is the latest one.
  for (int k = 102; k < 200; ++k) EXPECT_EQ(loop.tick(k * kTickNs).device[1], 0.0);
  // A NaN response force (no model) is rejected the same way.
  Feedback nan_force;
  nan_force.seq = 3;
  nan_force.force = {0, NAN, 0};
  loop.feedback_input().publish(nan_force);
  EXPECT_EQ(loop.tick(200 * kTickNs).device[1], 0.0);
  EXPECT_EQ(loop.rejected_feedback(), 2u);
}

// The map's commonForce over a response force that alternates between two humps of about the
// same weight (100 ms at 0.5 N, 110 ms at 0.8 N, response-force path, no smoother), one value
// per tick.
std::vector<double> common_force_over_two_humps(double hysteresis) {
  auto device = held_at(0.0);
  ServoConfig config;
  config.use_local_model = false;
  config.smooth_steps = 1;
  config.common_force.mode_hysteresis = hysteresis;
  ServoLoop loop(*device, config);
  std::vector<double> c;
  std::int64_t k = 0;
  for (int block = 0; block < 30; ++block) {
    Feedback fb;
    fb.seq = static_cast<std::uint64_t>(block + 1);
    fb.force = {0, block % 2 == 0 ? 0.5 : 0.8, 0};
    loop.feedback_input().publish(fb);
    for (int i = 0; i < (block % 2 == 0 ? 100 : 110); ++i, ++k) {
      loop.tick(k * kTickNs);
      c.push_back(loop.map().common_force());
    }
  }
  return c;
}

double log_range(const std::vector<double>& c, std::size_t from) {
  const auto [lo, hi] = std::minmax_element(c.begin() + static_cast<std::ptrdiff_t>(from), c.end());
  return std::log(*hi / *lo);
}

TEST(ServoLoop, MapGainIsContinuousAndHoldsBetweenTwoForceHumps) {
  const auto held = common_force_over_two_humps(ServoConfig{}.common_force.mode_hysteresis);
  const auto plain = common_force_over_two_humps(1.0);  // negative control
  // Continuous: the map's gain 1/c never steps. The follower (50 ms) moves ln c by at most
  // 1 - exp(-1/50) of its distance to the estimate per tick; from the 1 N fallback to ~0.5 N that
  // is under 1.5 % per tick, in both runs.
  for (const auto& c : {held, plain}) {
    double worst = 0;
    for (std::size_t k = 1; k < c.size(); ++k)
      worst = std::max(worst, std::abs(std::log(c[k] / c[k - 1])));
    EXPECT_LT(worst, 0.015);
  }
  // Held: after the first second the estimate stays on one hump (within 10 %); the plain mode
  // swings between them (0.5 N vs 0.8 N: ln 1.6 = 0.47) on every block.
  EXPECT_LT(log_range(held, 1000), std::log(1.1));
  EXPECT_GT(log_range(plain, 1000), std::log(1.3));
  EXPECT_TRUE(std::abs(held.back() - 0.5) < 0.1 || std::abs(held.back() - 0.8) < 0.1)
      << held.back();
}

TEST(ServoLoop, JumpInTheResponseForceIsSmoothedOverStepAmountTicks) {
  auto device = held_at(0.0);
  ServoConfig config;
  config.use_local_model = false;  // the paper's pipeline: map + smooth of the response force
  config.adaptive_common_force = false;
  ServoLoop loop(*device, config);
  Feedback fb;
  fb.seq = 1;
  loop.feedback_input().publish(fb);
  for (int k = 0; k < 10; ++k) loop.tick(k * kTickNs);
  fb.seq = 2;
  fb.force = {0, 50.0, 0};  // server units: far outside the device range
  loop.feedback_input().publish(fb);
  const double target = loop.map().apply(Eigen::Vector3d(0, 50, 0)).y();
  ASSERT_GT(target, 1.5);
  double previous = 0;
  for (int k = 0; k < 64; ++k) {
    const auto& row = loop.tick((10 + k) * kTickNs);
    EXPECT_LE(row.device[1] - previous, target / 64 + 1e-12) << k;
    EXPECT_GT(row.device[1], previous);
    EXPECT_NEAR(row.mapped[1], target, 1e-12);  // the trace shows the unsmoothed mapped force
    previous = row.device[1];
  }
  EXPECT_NEAR(previous, target, 1e-12);
  // The same packet again (same seq) does not restart anything.
  loop.feedback_input().publish(fb);
  EXPECT_NEAR(loop.tick(80 * kTickNs).device[1], target, 1e-12);
}

TEST(ServoLoop, JumpBetweenLocalModelsIsCrossFaded) {
  auto device = held_at(kFloorY - 0.002);
  ServoLoop loop(*device, unmapped());
  loop.feedback_input().publish(floor_feedback(1));
  for (int k = 0; k < 50; ++k) loop.tick(k * kTickNs);
  auto deeper = floor_feedback(2);
  deeper.model = plane_model({0, kFloorY + 0.002, 0}, {0, 1, 0}, kWallStiffness);  // +3 N at x
  loop.feedback_input().publish(deeper);
  // The blender's box FIR ramps the step in linearly over its fade (local_contact_model.h).
  constexpr int kFade = hvss::render::ContactModelBlender::kDefaultFadeTicks;
  double previous = 3.0;
  for (int k = 0; k < kFade; ++k) {
    const double f = loop.tick((50 + k) * kTickNs).device[1];
    EXPECT_LE(std::abs(f - previous), 3.0 / kFade + 1e-9) << k;
    previous = f;
  }
  EXPECT_NEAR(previous, 6.0, 1e-9);
}

struct Recorder final : hvss::servo::CommandSink {
  std::vector<hvss::servo::ToolCommand> commands;
  void publish(const hvss::servo::ToolCommand& c) noexcept override { commands.push_back(c); }
};

TEST(ServoLoop, PublishesOneCommandPerTickAndReportsFeedbackAge) {
  SimulatedPhantomConfig held;
  held.initial_position = {0.01, 0.02, 0.03};
  SimulatedPhantom sim(held, {});
  Recorder sink;
  sink.commands.reserve(100);
  ServoLoop loop(sim, {}, &sink);
  Feedback fb;
  fb.seq = 9;
  fb.receive_time_ns = 2 * kTickNs;
  for (int k = 0; k < 10; ++k) {
    if (k == 3) loop.feedback_input().publish(fb);
    const auto& row = loop.tick(k * kTickNs);
    if (k >= 3) {
      EXPECT_EQ(row.feedback_seq, 9u);
      EXPECT_NEAR(row.feedback_age_ms, k - 2.0, 1e-12);
    }
  }
  ASSERT_EQ(sink.commands.size(), 10u);
  for (std::size_t i = 0; i < 10; ++i) {
    EXPECT_EQ(sink.commands[i].seq, i + 1);
    EXPECT_EQ(sink.commands[i].device_time_ns, static_cast<std::int64_t>(i) * kTickNs);
  }
  EXPECT_NEAR(sink.commands.back().position[0], 0.01, 0.023e-3);
  EXPECT_NEAR(sink.commands.back().position[2], 0.03, 0.023e-3);
}

TEST(ServoRun, VirtualClockIsDeterministicAndRealClockKeepsTime) {
  SimulatedPhantom a({}, press(kFloorY - 0.01, 0.3)), b({}, press(kFloorY - 0.01, 0.3));
  ServoLoop la(a, {}), lb(b, {});
  la.feedback_input().publish(floor_feedback(1));
  lb.feedback_input().publish(floor_feedback(1));
  hvss::servo::RunOptions options;
  options.duration_s = 1.0;
  options.virtual_clock = true;
  const auto sa = hvss::servo::run(la, options);
  const auto sb = hvss::servo::run(lb, options);
  EXPECT_EQ(sa.ticks, 1000u);
  EXPECT_EQ(sa.overruns, 0u);
  EXPECT_EQ(a.true_position(), b.true_position());  // bit-identical runs
  EXPECT_EQ(sa.variance, sb.variance);
  EXPECT_GT(sa.tick_work_us_median, 0.0);

  SimulatedPhantom c({}, {});
  ServoLoop lc(c, {});
  options.virtual_clock = false;
  options.duration_s = 0.3;
  const auto t0 = hvss::servo::monotonic_ns();
  const auto sc = hvss::servo::run(lc, options);
  const double elapsed = static_cast<double>(hvss::servo::monotonic_ns() - t0) * 1e-9;
  EXPECT_EQ(sc.ticks, 300u);
  EXPECT_GE(elapsed, 0.299);
  EXPECT_LT(elapsed, 1.0);  // judged loosely: a shared machine, distributions not samples
  EXPECT_GT(sc.tick_work_us_median, 0.0);
  EXPECT_LT(sc.tick_work_us_median, 200.0);
  RecordProperty("tick_work_us_median", std::to_string(sc.tick_work_us_median));
  RecordProperty("lateness_us_p99", std::to_string(sc.lateness_us_p99));
}

}  // namespace
