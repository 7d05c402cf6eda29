// The passivity observer / controller (client/servo/passivity_controller.h, Hannaford & Ryu 2002)
// against analytic energies: a passive spring and damper leave it inactive, an active element (a
// negative damper, a delayed stiff wall) is made passive with the dissipated energy accounted,
// the force bound holds, v = 0 gives no NaN, and in a closed loop a delayed wall that oscillates
// without the controller is kept stable with it.
#include "client/servo/passivity_controller.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace {

using hvss::servo::PassivityConfig;
using hvss::servo::PassivityController;

constexpr double kDt = 1e-3;

// A prescribed motion along y: x(n), and the velocity a device estimates from it (backward
// difference, what an encoder-based velocity is).
struct Motion {
  std::vector<double> x, v;
};
Motion sinusoid(double centre, double amplitude, double hz, int ticks) {
  Motion m;
  for (int n = 0; n <= ticks; ++n) {
    m.x.push_back(centre + amplitude * std::sin(2 * std::numbers::pi * hz * n * kDt));
    m.v.push_back(n == 0 ? 0.0 : (m.x[n] - m.x[n - 1]) / kDt);
  }
  return m;
}

Eigen::Vector3d along_y(double f) { return {0, f, 0}; }

// The largest dip below zero the PC allows: the prediction misses max_force |dv| dT per tick.
double tolerance(const Motion& m, double max_force = 7.9) {
  double dv = 0;
  for (std::size_t n = 1; n < m.v.size(); ++n) dv = std::max(dv, std::abs(m.v[n] - m.v[n - 1]));
  return max_force * dv * kDt;
}

TEST(PassivityController, PassiveSpringAndDamperLeaveItInactiveAndUntouched) {
  // A wall below y = 0 (k = 1.5 N/mm) plus a damper b = 3 N s/m (above Colgate's k dT / 2 =
  // 0.75 N s/m, so the sampled wall is passive); the tool moves in and out of it.
  const double k = 1500, b = 3;
  const auto m = sinusoid(0.0, 0.004, 2.0, 3000);
  PassivityController pc;
  double min_energy = 0;
  for (std::size_t n = 0; n < m.x.size(); ++n) {
    const Eigen::Vector3d f = along_y(k * std::max(0.0, -m.x[n]) - b * m.v[n]);
    const Eigen::Vector3d out = pc.apply(f, along_y(m.v[n]));
    ASSERT_EQ(out, f) << n;  // bit-identical: the PC does nothing to a passive port
    min_energy = std::min(min_energy, pc.energy());
  }
  EXPECT_EQ(pc.active_ticks(), 0u);
  EXPECT_EQ(pc.dissipated_energy(), 0.0);
  EXPECT_GE(min_energy, 0.0);
  // What the damper took, b * integral v^2 dt = b A^2 w^2 t / 2 over whole periods, less the
  // zero-order-held wall's activity k/2 sum dx^2 over the ticks in contact (see the next test).
  const double w = 2 * std::numbers::pi * 2.0;
  double wall_activity = 0;
  for (std::size_t n = 1; n < m.x.size(); ++n)
    if (m.x[n - 1] < 0) wall_activity += k / 2 * (m.x[n] - m.x[n - 1]) * (m.x[n] - m.x[n - 1]);
  EXPECT_NEAR(pc.energy(), b * 0.004 * 0.004 * w * w * 3.0 / 2 - wall_activity, 0.01 * pc.energy());
}

TEST(PassivityController, ObserverBooksTheSampledWallsActivityExactly) {
  // Always in contact (x from -1 to -7 mm): a zero-order-held wall F = k p(n-1) over each tick
  // absorbs sum k p(n-1) (p(n) - p(n-1)) = k/2 (p_N^2 - p_0^2) - k/2 sum dp^2: it is ACTIVE by
  // k/2 sum dp^2 (Colgate & Schenkel 1997). The observer must see exactly that.
  const double k = 1000;
  const auto m = sinusoid(-0.004, 0.003, 1.5, 2000);
  PassivityController po({kDt, 1e9, 0, 0});
  double sum_dp2 = 0;
  for (std::size_t n = 0; n < m.x.size(); ++n) {
    const Eigen::Vector3d f = along_y(k * -m.x[n]);
    (void)po.apply(f, along_y(m.v[n]));
    if (n > 0) sum_dp2 += (m.x[n] - m.x[n - 1]) * (m.x[n] - m.x[n - 1]);
  }
  const double p0 = -m.x.front(), pn = -m.x.back();
  EXPECT_NEAR(po.environment_energy(), k / 2 * (pn * pn - p0 * p0) - k / 2 * sum_dp2, 1e-12);
  EXPECT_LT(po.environment_energy() - k / 2 * (pn * pn - p0 * p0), -1e-5);  // active, visibly
}

TEST(PassivityController, NegativeDamperIsMadePassiveAndTheDissipationBooked) {
  // F = +b v pushes along the motion: it generates about b |v|^2 per second.
  const double b = 5;
  const auto m = sinusoid(0.0, 0.01, 1.0, 2000);
  PassivityController pc({kDt, 7.9, 1e-4, 0});
  double min_energy = 0, peak = 0;
  for (std::size_t n = 0; n < m.x.size(); ++n) {
    const Eigen::Vector3d v = along_y(m.v[n]);
    peak = std::max(peak, pc.apply(b * v, v).norm());
    min_energy = std::min(min_energy, pc.energy());
  }
  const double tol = tolerance(m);
  EXPECT_GE(min_energy, -tol);
  // The element generated b A^2 w^2 t / 2 over whole periods (it would have, unguarded) ...
  const double w = 2 * std::numbers::pi;
  const double generated = b * 0.01 * 0.01 * w * w * 2.0 / 2;
  EXPECT_NEAR(-pc.environment_energy(), generated, 0.01 * generated);
  // ... and the PC dissipated it all: the port ends near zero, and the books balance.
  EXPECT_NEAR(pc.energy(), pc.environment_energy() + pc.dissipated_energy(), 1e-12);
  EXPECT_NEAR(pc.dissipated_energy(), -pc.environment_energy(), 2 * tol);
  // The controlled port is a near-zero force: the damper cancels the negative damper.
  EXPECT_LT(peak, 0.01);
}

TEST(PassivityController, DelayedStiffWallIsMadePassive) {
  // The wall a client renders from 20 ms old positions: F(n) = k p(n - 20). Pushed in and out at
  // 3 Hz it gives back more than it took (the force on the way out is that of deeper positions).
  const double k = 1500;
  const int delay = 20;
  const auto m = sinusoid(-0.002, 0.004, 3.0, 4000);
  PassivityController pc({kDt, 7.9, 1e-4, 0});
  double min_energy = 0, peak = 0;
  for (std::size_t n = 0; n < m.x.size(); ++n) {
    const double old_x = m.x[n >= delay ? n - delay : 0];
    const Eigen::Vector3d f = along_y(k * std::max(0.0, -old_x));
    const Eigen::Vector3d out = pc.apply(f, along_y(m.v[n]));
    min_energy = std::min(min_energy, pc.energy());
    peak = std::max(peak, out.norm());
  }
  EXPECT_LT(pc.environment_energy(), -0.01);  // active: it generated > 10 mJ in 4 s
  EXPECT_GE(min_energy, -tolerance(m));       // guarded: never more than one tick's miss
  EXPECT_GT(pc.active_ticks(), 100u);
  EXPECT_NEAR(pc.energy(), pc.environment_energy() + pc.dissipated_energy(), 1e-12);
  EXPECT_GE(pc.dissipated_energy(), -pc.environment_energy() - tolerance(m));
  EXPECT_LE(peak, 7.9 + 1e-12);
}

TEST(PassivityController, TheForceBoundHoldsAndTheDeficitIsCarried) {
  PassivityController pc({kDt, 7.9, 1e-4, 0});
  const Eigen::Vector3d v(0.06, -0.08, 0);  // 0.1 m/s
  const Eigen::Vector3d push = 7.9 * v.normalized();
  // A later stage (a rate limit) kept pushing along the motion for 10 ticks whatever the PC
  // asked: 10 * 7.9 N * 0.1 m/s * 1 ms = 7.9 mJ generated.
  for (int n = 0; n < 11; ++n) {
    (void)pc.apply(Eigen::Vector3d::Zero(), v);
    pc.written(push);
  }
  EXPECT_NEAR(pc.energy(), -7.9e-3, 1e-12);
  // Now the PC has the device: full reverse force 7.9 N, never more, 0.79 mJ per tick.
  int ticks = 0;
  for (; pc.energy() + 0.79e-3 < 0 && ticks < 100; ++ticks) {
    const Eigen::Vector3d out = pc.apply(Eigen::Vector3d::Zero(), v);
    EXPECT_LE(out.norm(), 7.9 + 1e-12);
    EXPECT_NEAR(out.dot(v.normalized()), -7.9, 1e-9) << ticks;
  }
  // The first of these ticks books the 11th push (-8.69 mJ); each tick then pays back 0.79 mJ,
  // booked on the following tick: 11 ticks until the prediction reaches zero.
  EXPECT_EQ(ticks, 11);
  EXPECT_GE(pc.limited_ticks(), 9u);
}

TEST(PassivityController, TheDampingCapHolds) {
  PassivityController pc;  // default cap 80 N s/m
  const Eigen::Vector3d v(0, 0.01, 0);
  for (int n = 0; n < 20; ++n) (void)pc.apply(Eigen::Vector3d(0, 5, 0), v);
  EXPECT_LE(pc.damping(), 80.0);
  EXPECT_GT(pc.limited_ticks(), 0u);
}

TEST(PassivityController, ZeroAndTinyVelocitiesGiveNoNaN) {
  PassivityController held({kDt, 7.9, 1e-4, 0});
  (void)held.apply({0, 7.9, 0}, {0, 0.05, 0});
  (void)held.apply({0, 7.9, 0}, {0, 0.05, 0});  // E < 0 now: the PC would act if it could
  for (const Eigen::Vector3d& vel : {Eigen::Vector3d::Zero().eval(), Eigen::Vector3d(0, 1e-300, 0),
                                     Eigen::Vector3d(0, 5e-5, 0)}) {
    const Eigen::Vector3d f(0, 2.0, 0);
    const Eigen::Vector3d out = held.apply(f, vel);
    EXPECT_TRUE(out.allFinite());
    EXPECT_EQ(out, f);  // below min_speed: no damping
    EXPECT_EQ(held.damping(), 0.0);
    EXPECT_TRUE(std::isfinite(held.energy()));
  }
  // min_speed 0 and v = 0 exactly: still no division by zero.
  PassivityController zero({kDt, 7.9, 0, 0});
  EXPECT_TRUE(zero.apply({0, 3, 0}, Eigen::Vector3d::Zero()).allFinite());
  EXPECT_TRUE(zero.apply({0, 3, 0}, Eigen::Vector3d::Zero()).allFinite());
  EXPECT_EQ(zero.energy(), 0.0);
  // Non-finite inputs do not poison the energy.
  EXPECT_TRUE(std::isnan(zero.apply({0, NAN, 0}, {0, 0.1, 0}).y()));
  EXPECT_EQ(zero.apply({0, 20, 0}, {0, NAN, 0}), Eigen::Vector3d(0, 7.9, 0));
  EXPECT_TRUE(std::isfinite(zero.energy()));
}

TEST(PassivityController, WrittenIsTheForceTheObserverBooks) {
  PassivityController pc;
  (void)pc.apply({0, 1.0, 0}, Eigen::Vector3d::Zero());
  pc.written({0, 0.5, 0});                    // the rate limit let only 0.5 N through
  (void)pc.apply({0, 1.0, 0}, {0, -0.1, 0});  // pressed into it for 1 ms at 0.1 m/s
  EXPECT_NEAR(pc.energy(), 0.5 * 0.1 * kDt, 1e-15);
}

TEST(PassivityController, BadConfigIsRejected) {
  EXPECT_THROW(PassivityController({0, 7.9, 1e-4, 0}), std::invalid_argument);
  EXPECT_THROW(PassivityController({kDt, 0, 1e-4, 0}), std::invalid_argument);
  EXPECT_THROW(PassivityController({kDt, 7.9, -1, 0}), std::invalid_argument);
  EXPECT_THROW(PassivityController({kDt, 7.9, 1e-4, NAN}), std::invalid_argument);
  EXPECT_THROW(PassivityController({kDt, 7.9, 1e-4, -1}), std::invalid_argument);
  EXPECT_THROW(PassivityController({NAN, 7.9, 1e-4, 0}), std::invalid_argument);
}

// ---- Closed loop: a hand holding the tool against a wall rendered from delayed positions ----

struct Plant {
  double mass = 0.1;       // kg: device + hand
  double hand_k = 300;     // N/m: the hand's grip stiffness to its target
  double hand_b = 2;       // N s/m: the hand's damping
  double target = -0.005;  // m: the hand aims 5 mm into the wall
};

struct LoopResult {
  std::vector<double> x;
  double min_energy = 0;
  double peak_force = 0;
};

// The wall (k, below y = 0) is evaluated at the position `delay` ticks old: what a client does
// that renders the server's force while the round trip is `delay` ms. Plant: semi-implicit Euler
// with 10 sub-steps per tick and the tick's force held (a zero-order hold, as the device does).
LoopResult closed_loop(double k, int delay, bool guard, double seconds, const Plant& p = {}) {
  PassivityController pc;  // the defaults, damping cap included
  std::deque<double> history(static_cast<std::size_t>(delay) + 1, 0.0);
  double x = 0.002, v = 0, previous_x = x;
  LoopResult r;
  for (int n = 0; n < static_cast<int>(seconds / kDt); ++n) {
    const double measured_v = (x - previous_x) / kDt;
    previous_x = x;
    history.push_back(x);
    history.pop_front();
    const double old_x = history.front();
    Eigen::Vector3d f = along_y(k * std::max(0.0, -old_x));
    if (f.norm() > 7.9) f *= 7.9 / f.norm();
    if (guard) f = pc.apply(f, along_y(measured_v));
    r.peak_force = std::max(r.peak_force, f.norm());
    for (int s = 0; s < 10; ++s) {
      const double h = kDt / 10;
      const double a = (f.y() + p.hand_k * (p.target - x) - p.hand_b * v) / p.mass;
      v += a * h;
      x += v * h;
    }
    r.x.push_back(x);
    r.min_energy = std::min(r.min_energy, pc.energy());
  }
  return r;
}

double swing(const std::vector<double>& x, double from, double to) {
  const auto [lo, hi] = std::minmax_element(x.begin() + static_cast<long>(from / kDt),
                                            x.begin() + static_cast<long>(to / kDt));
  return *hi - *lo;
}

TEST(PassivityController, DelayedWallOscillatesWithoutTheGuardAndSettlesWithIt) {
  // Hand (0.1 kg, 300 N/m, 2 N s/m) aiming 5 mm into a 1.5 N/mm wall rendered from positions
  // 5..50 ms old. Unguarded, the lag makes the wall a negative damper (~ -k delay, far above the
  // hand's 2 N s/m): a bouncing limit cycle of tens of mm. With the guard it settles.
  // (At 100-200 ms of pure delay the guard still bounds force and energy but leaves a slow
  // cycle: the cap on the damping is what keeps the sampled damper itself passive. Rendering the
  // local model at the current position, not a delayed force, is what handles long delays.)
  for (int delay : {5, 20, 50}) {
    const auto bare = closed_loop(1500, delay, false, 6.0);
    const auto guarded = closed_loop(1500, delay, true, 6.0);
    EXPECT_GT(swing(bare.x, 5, 6), 10e-3) << delay;  // negative control: it does fail unguarded
    EXPECT_LT(swing(guarded.x, 5, 6), 0.05e-3) << delay;
    EXPECT_LE(guarded.peak_force, 7.9 + 1e-12);
    // Settled where the hand and the wall balance: 300 (5 mm - p) = 1500 p -> p = 0.83 mm.
    EXPECT_NEAR(guarded.x.back(), -0.005 * 300 / 1800, 0.05e-3) << delay;
  }
}

}  // namespace
