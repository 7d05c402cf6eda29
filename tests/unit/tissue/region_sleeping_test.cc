// Region sleeping (server/tissue/active_region.h): per-node sleep and wake, the wake front, the
// difference it makes to a run (bounded by a tolerance that follows from the thresholds), energy
// and momentum, both tissue tiers, both preconditioners.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "server/tissue/mass_point_model.h"
#include "tests/unit/tissue/tissue_test_util.h"

namespace hvss::tissue {
namespace {

constexpr double kDt = 4e-3;  // the kidney scene's tissue step
constexpr double kPress = 0.01;

// Thresholds loose enough that a local press leaves the far end of the bar asleep (the defaults,
// 1e-6, wake all of this small bar).
ImplicitSolverOptions loose(bool sleeping = true) {
  ImplicitSolverOptions o;
  o.sleeping = sleeping;
  o.sleep_force = 1e-5;
  o.sleep_velocity = 1e-5;
  return o;
}

// A 160 x 20 x 20 mm bar lying on its fixed bottom face, damped as the kidney (0.01 s).
MassPointModel bar(ImplicitSolverOptions o, TissueModelKind tier = TissueModelKind::mass_point) {
  BodySpec b = testing::box_body("bar", 16, 2, 2, {0.16, 0.02, 0.02}, testing::soft_material(0.01));
  b.model = tier;
  for (std::size_t i = 0; i < b.mesh.points.size(); ++i) {
    if (b.mesh.points[i].z() < 1e-9) b.fixed_nodes.push_back(static_cast<mesh::Index>(i));
  }
  MassPointModel m({b}, {}, IntegratorKind::implicit_euler);
  m.set_solver_options(o);
  return m;
}

int nearest(const MassPointModel& m, const Eigen::Vector3d& p) {
  int best = 0;
  for (int i = 1; i < m.node_count(); ++i) {
    if ((m.positions()[i] - p).norm() < (m.positions()[best] - p).norm()) best = i;
  }
  return best;
}
int pressed(const MassPointModel& m) { return nearest(m, {0, 0.01, 0.02}); }  // top, x = 0 end
int far_end(const MassPointModel& m) { return nearest(m, {0.16, 0.01, 0.02}); }

void run(MassPointModel& m, double seconds) {
  for (int k = 0; k < static_cast<int>(std::lround(seconds / kDt)); ++k) {
    m.step(kDt);
    ASSERT_TRUE(m.finite()) << "step " << k;
  }
}

// Rest 0.1 s (everything falls asleep), press the x = 0 end for 0.3 s, release 0.3 s.
struct Run {
  std::vector<Eigen::Vector3d> pressed_state, released_state;
  int min_awake_pressing = 1 << 30, max_awake_pressing = 0;
};
Run press_release(MassPointModel& m) {
  Run out;
  run(m, 0.1);
  m.set_external_force(pressed(m), {0, 0, -kPress});
  for (int k = 0; k < 75; ++k) {
    m.step(kDt);
    out.min_awake_pressing = std::min(out.min_awake_pressing, m.last_step_stats().awake_nodes);
    out.max_awake_pressing = std::max(out.max_awake_pressing, m.last_step_stats().awake_nodes);
  }
  out.pressed_state.assign(m.positions().begin(), m.positions().end());
  m.clear_external_forces();
  run(m, 0.3);
  out.released_state.assign(m.positions().begin(), m.positions().end());
  return out;
}

double max_difference(const std::vector<Eigen::Vector3d>& a,
                      const std::vector<Eigen::Vector3d>& b) {
  double d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, (a[i] - b[i]).norm());
  return d;
}

TEST(RegionSleeping, ALocalPressLeavesTheFarRegionAsleepAndWakesWhereItTouches) {
  MassPointModel m = bar(loose());
  run(m, 0.1);
  ASSERT_TRUE(m.asleep()) << "a bar at rest sleeps whole";
  const int free = m.awake_node_count() + [&] {
    int asleep = 0;
    for (int i = 0; i < m.node_count(); ++i) asleep += m.asleep(i) ? 1 : 0;
    return asleep;
  }();
  const int p = pressed(m);
  m.set_external_force(p, {0, 0, -1e-7});  // below sleep_force: no wake
  EXPECT_TRUE(m.asleep(p));
  m.set_external_force(p, {0, 0, -kPress});  // a touch: the node wakes at once
  EXPECT_FALSE(m.asleep(p));
  EXPECT_FALSE(m.asleep());
  int widest = 0;
  for (int k = 0; k < 50; ++k) {
    m.step(kDt);
    widest = std::max(widest, m.last_step_stats().awake_nodes);
  }
  EXPECT_LT(m.positions()[p].z(), m.rest_positions()[p].z() - 1e-5) << "the touched node moves";
  EXPECT_GT(widest, 10) << "the wake front spread from the touched node";
  EXPECT_LT(widest, free) << "the far end of the bar never had to wake";
  EXPECT_TRUE(m.asleep(far_end(m)));
  EXPECT_EQ(m.positions()[far_end(m)], m.rest_positions()[far_end(m)]);
}

// The tolerance, from the thresholds: an asleep node carries at most 2 sleep_force unbalanced
// (active_region.h), so the state differs from the awake run's by at most the static response
// to such forces on every free node, |dx| <= c_max * 2 sleep_force * n_free with c_max the
// largest compliance (displacement per newton) of the bar, measured here as the pressed node's
// own (the free corner of a bar on its bottom face is its most compliant point), plus what
// sleep_velocity would still have moved over the settling time (0.1 s) on each node.
void expect_sleeping_changes_the_run_within_tolerance(TissueModelKind tier) {
  MassPointModel on = bar(loose(true), tier);
  MassPointModel off = bar(loose(false), tier);
  const Run a = press_release(off);
  const Run b = press_release(on);
  EXPECT_EQ(a.min_awake_pressing, a.max_awake_pressing) << "without sleeping every node steps";
  EXPECT_LT(b.min_awake_pressing, a.min_awake_pressing) << "with it, only part of the bar";
  const int p = pressed(off);
  const double deflection = (a.pressed_state[p] - off.rest_positions()[p]).norm();
  ASSERT_GT(deflection, 1e-5);
  const double compliance = deflection / kPress;
  const ImplicitSolverOptions o = loose();
  const double tolerance =
      compliance * 2 * o.sleep_force * a.min_awake_pressing + o.sleep_velocity * 0.1;
  const double pressed_diff = max_difference(a.pressed_state, b.pressed_state);
  const double released_diff = max_difference(a.released_state, b.released_state);
  EXPECT_LT(pressed_diff, tolerance) << "deflection " << deflection;
  EXPECT_LT(released_diff, tolerance);
  // Not trivially: the two runs differ (the test could otherwise pass with sleeping doing nothing).
  EXPECT_GT(pressed_diff + released_diff, 0);
}

TEST(RegionSleeping, ChangesAPressByLessThanTheThresholdsAllowMassPoints) {
  expect_sleeping_changes_the_run_within_tolerance(TissueModelKind::mass_point);
}
TEST(RegionSleeping, ChangesAPressByLessThanTheThresholdsAllowCorotationalFem) {
  expect_sleeping_changes_the_run_within_tolerance(TissueModelKind::corotational_fem);
}

// The coarse space follows a changing active set (coarse_space.h, mask): every solve converges,
// and the two preconditioners give the same run to the CG tolerance.
TEST(RegionSleeping, BothPreconditionersConvergeAsTheActiveSetChanges) {
  std::vector<std::vector<Eigen::Vector3d>> out;
  for (auto pc : {ImplicitSolverOptions::Preconditioner::two_level,
                  ImplicitSolverOptions::Preconditioner::block_jacobi}) {
    ImplicitSolverOptions o = loose();
    o.preconditioner = pc;
    o.coarse_nodes_per_aggregate = 20;
    o.cg_tolerance = 1e-9;
    o.cg_max_iterations = 2000;
    MassPointModel m = bar(o);
    run(m, 0.1);
    m.set_external_force(pressed(m), {0, 0, -kPress});
    int changes = 0, last = m.awake_node_count();
    for (int k = 0; k < 100; ++k) {
      m.step(kDt);
      const StepStats& st = m.last_step_stats();
      EXPECT_TRUE(st.cg_converged) << "step " << k;
      if (st.awake_nodes != last) ++changes;
      last = st.awake_nodes;
    }
    EXPECT_GT(changes, 3) << "the active set should change during the press";
    out.emplace_back(m.positions().begin(), m.positions().end());
  }
  EXPECT_LT(max_difference(out[0], out[1]), 1e-8);
}

// A free body drifting faster than sleep_velocity never sleeps: momentum is kept (implicit Euler
// conserves it exactly for internal forces). Energy of a released, stretched free body never
// grows with sleeping on: falling asleep zeroes a velocity, waking starts from rest, and a frozen
// node does no work.
TEST(RegionSleeping, KeepsMomentumOfAMovingBodyAndNeverAddsEnergy) {
  BodySpec b = testing::box_body("free", 4, 2, 2, {0.04, 0.02, 0.02}, testing::soft_material(0.01));
  MassPointModel m({b}, {}, IntegratorKind::implicit_euler);
  m.set_solver_options(loose());
  auto momentum = [&] {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int i = 0; i < m.node_count(); ++i) p += m.masses()[i] * m.velocities()[i];
    return p;
  };
  for (int i = 0; i < m.node_count(); ++i) m.move_node(i, m.positions()[i], {2e-4, 0, 0});
  const Eigen::Vector3d p0 = momentum();
  run(m, 0.5);
  EXPECT_EQ(m.awake_node_count(), m.node_count());
  EXPECT_LE((momentum() - p0).norm(), 1e-9 * p0.norm());

  MassPointModel s({b}, {}, IntegratorKind::implicit_euler);
  ImplicitSolverOptions tight = loose();
  tight.cg_tolerance =
      1e-10;  // as TissueIntegrators' test: a loose solve is not exactly dissipative
  tight.cg_force_floor = 0;
  tight.cg_max_iterations = 500;
  s.set_solver_options(tight);
  std::mt19937 rng(3);
  for (int i = 0; i < s.node_count(); ++i) {
    s.move_node(i, s.positions()[i] + testing::random_vector(rng, 2e-4));
  }
  double e_prev = s.kinetic_energy() + s.potential_energy();
  bool some_slept = false;
  for (int k = 0; k < 250; ++k) {
    s.step(kDt);
    ASSERT_TRUE(s.finite());
    const double e = s.kinetic_energy() + s.potential_energy();
    EXPECT_LE(e, e_prev * (1 + 1e-6)) << "step " << k;  // as TissueIntegrators' implicit test
    e_prev = e;
    some_slept = some_slept || s.awake_node_count() < s.node_count();
  }
  EXPECT_TRUE(some_slept);
}

// A body resting against a load that the server re-sets every step with rounding-level changes
// (a held contact) goes to sleep, and stays asleep (rounding-level load changes do not wake it).
TEST(RegionSleeping, ABodyHeldUnderAConstantContactSleeps) {
  MassPointModel m = bar(loose());
  const int p = pressed(m);
  for (int k = 0; k < 400; ++k) {
    // The same 10 mN, perturbed in its last bits as a recomputed contact force is.
    const double wiggle = (k % 2 ? 1 : -1) * 1e-17;
    m.set_external_force(p, {0, 0, -kPress + wiggle}, 50.0 * Eigen::Matrix3d::Identity());
    m.step(kDt);
  }
  EXPECT_TRUE(m.asleep()) << m.awake_node_count() << " nodes still awake";
  EXPECT_LT(m.positions()[p].z(), m.rest_positions()[p].z() - 1e-5) << "asleep where pressed";
}

}  // namespace
}  // namespace hvss::tissue
