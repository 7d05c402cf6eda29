// The step deadline of the implicit solve (ImplicitSolverOptions::step_budget): on a virtual clock
// that advances one unit per reading, so a budget is a number of CG products and nothing here
// depends on the machine's speed.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <vector>

#include "server/tissue/mass_point_model.h"
#include "tests/unit/tissue/tissue_test_util.h"

namespace hvss::tissue {
namespace {

constexpr double kDt = 4e-3;  // the scenes' tissue step
constexpr double kLoad = 0.05;

// A virtual clock: each reading advances it by one unit while `running`, so a step's budget of
// b units lets CG make about b products (the model reads it when the step starts, before and
// after a coarse refresh, and after each product).
struct VirtualClock {
  double now = 0;
  bool running = true;
  std::function<double()> reader() {
    return [this] { return running ? now += 1 : now; };
  }
};

// A 40 x 20 x 20 mm block clamped at x = 0, damped as the kidney scene, mass points or FEM.
MassPointModel clamped_block(const ImplicitSolverOptions& o,
                             TissueModelKind tier = TissueModelKind::mass_point) {
  BodySpec b =
      testing::box_body("block", 8, 4, 4, {0.04, 0.02, 0.02}, testing::soft_material(0.01));
  b.fixed_nodes = testing::nodes_with_x_below(b.mesh, 1e-9);
  b.model = tier;
  MassPointModel m({b}, {}, IntegratorKind::implicit_euler);
  m.set_solver_options(o);
  return m;
}

// Nodes of the free end (x = 40 mm), where the load goes.
std::vector<int> free_end(const MassPointModel& m) {
  std::vector<int> out;
  for (int i = 0; i < m.node_count(); ++i) {
    if (m.rest_positions()[i].x() > 0.04 - 1e-9) out.push_back(i);
  }
  return out;
}

void load_end(MassPointModel& m, double newtons) {
  const std::vector<int> end = free_end(m);
  for (int i : end) {
    m.set_external_force(i, {0, 0, -newtons / static_cast<double>(end.size())});
  }
}

double end_deflection(const MassPointModel& m) {
  double sum = 0;
  const std::vector<int> end = free_end(m);
  for (int i : end) sum += m.positions()[i].z() - m.rest_positions()[i].z();
  return sum / static_cast<double>(end.size());
}

ImplicitSolverOptions awake() {
  ImplicitSolverOptions o;
  o.sleeping = false;  // every step solves: the budget is what is tested
  return o;
}

// The same block twice, loaded at its free end: `full` without a budget, `cut` with `budget`
// units of `clock`.
struct FullAndCut {
  std::unique_ptr<VirtualClock> clock;
  MassPointModel full, cut;
};
FullAndCut loaded_pair(double budget, TissueModelKind tier) {
  auto clock = std::make_unique<VirtualClock>();
  ImplicitSolverOptions o = awake();
  o.step_budget = budget;
  o.cg_budget_min_iterations = 1;  // the deadline at its finest: one product
  o.clock = clock->reader();
  FullAndCut p{std::move(clock), clamped_block(awake(), tier), clamped_block(o, tier)};
  load_end(p.full, kLoad);
  load_end(p.cut, kLoad);
  return p;
}

TEST(StepBudget, ABudgetThatIsNeverReachedChangesNothing) {
  for (const TissueModelKind tier :
       {TissueModelKind::mass_point, TissueModelKind::corotational_fem}) {
    auto [clock, plain, budgeted] = loaded_pair(1e9, tier);
    for (int k = 0; k < 60; ++k) {
      const double f = k < 30 ? kLoad : 0.3 * kLoad;  // a step load, then a release
      load_end(plain, f);
      load_end(budgeted, f);
      plain.step(kDt);
      budgeted.step(kDt);
      ASSERT_FALSE(budgeted.last_step_stats().budget_hit) << k;
      ASSERT_EQ(plain.last_step_stats().cg_iterations, budgeted.last_step_stats().cg_iterations)
          << k;
      for (int i = 0; i < plain.node_count(); ++i) {
        ASSERT_EQ(plain.positions()[i], budgeted.positions()[i]) << "step " << k << " node " << i;
        ASSERT_EQ(plain.velocities()[i], budgeted.velocities()[i]) << "step " << k << " node " << i;
      }
    }
    EXPECT_EQ(budgeted.solver_totals().budget_hits, 0);
    EXPECT_EQ(budgeted.solver_totals().steps, 60);
  }
}

TEST(StepBudget, AHitIsReportedAndLeavesAFiniteBoundedState) {
  // The first loaded step, solved in full and stopped after 2 products.
  auto [clock, full, cut] = loaded_pair(2, TissueModelKind::mass_point);
  full.step(kDt);
  ASSERT_GT(full.last_step_stats().cg_iterations, 4) << "the step must need more than the budget";
  cut.step(kDt);
  const StepStats& st = cut.last_step_stats();
  EXPECT_TRUE(st.budget_hit);
  EXPECT_FALSE(st.cg_converged);
  EXPECT_GE(st.cg_iterations, 1);
  EXPECT_LE(st.cg_iterations, 2);
  EXPECT_GT(st.cg_relative_residual, cut.solver_options().cg_tolerance);
  EXPECT_EQ(cut.solver_totals().budget_hits, 1);
  EXPECT_EQ(cut.solver_totals().worst_residual_left, st.cg_relative_residual);
  EXPECT_TRUE(cut.finite());
  // PCG never raises the energy-norm error above its start (here dv = 0): the truncated step
  // moves the block the same way as the full one, and not beyond it by much.
  double moved = 0, full_moved = 0;
  for (int i = 0; i < cut.node_count(); ++i) {
    moved = std::max(moved, (cut.positions()[i] - cut.rest_positions()[i]).norm());
    full_moved = std::max(full_moved, (full.positions()[i] - full.rest_positions()[i]).norm());
  }
  EXPECT_GT(moved, 0);
  EXPECT_LT(moved, 2 * full_moved);
  EXPECT_LT(end_deflection(cut), 0);
}

TEST(StepBudget, ACutSolveStillMakesTheMinimumProducts) {
  // A deadline that has passed before the solve starts: the default floor of products holds.
  auto clock = std::make_unique<VirtualClock>();
  ImplicitSolverOptions o = awake();
  o.step_budget = 1e-9;
  o.clock = clock->reader();
  MassPointModel m = clamped_block(o);
  load_end(m, kLoad);
  m.step(kDt);
  EXPECT_TRUE(m.last_step_stats().budget_hit);
  EXPECT_EQ(m.last_step_stats().cg_iterations, ImplicitSolverOptions{}.cg_budget_min_iterations);
}

TEST(StepBudget, TheNextStepConvergesFromWhereItStopped) {
  // Steps 0-1 run out of budget after 2 products; from step 2 on the clock stops (no deadline
  // can pass): each step converges in about the products the uncut run needs, and the run
  // rejoins the one that never had a budget.
  for (const TissueModelKind tier :
       {TissueModelKind::mass_point, TissueModelKind::corotational_fem}) {
    auto [clock, full, cut] = loaded_pair(2, tier);
    double deflection_gap_after_cut = 0;
    for (int k = 0; k < 250; ++k) {
      clock->running = k < 2;
      full.step(kDt);
      cut.step(kDt);
      const StepStats& st = cut.last_step_stats();
      EXPECT_EQ(st.budget_hit, k < 2) << k;
      if (k == 1) deflection_gap_after_cut = std::abs(end_deflection(cut) - end_deflection(full));
      if (k >= 2) {
        EXPECT_TRUE(st.cg_converged) << k;
        EXPECT_LT(st.cg_iterations, 4 * std::max(1, full.last_step_stats().cg_iterations)) << k;
      }
      ASSERT_TRUE(cut.finite()) << k;
    }
    EXPECT_EQ(cut.solver_totals().budget_hits, 2);
    ASSERT_GT(deflection_gap_after_cut, 0);
    // What the cut steps left is taken up by the following ones: the gap they opened (a phase lag
    // of the block's swing, ~3 % of its deflection) dies out with the damping, and after 1 s the
    // two runs agree to the solver's own tolerance.
    const double gap = std::abs(end_deflection(cut) - end_deflection(full));
    EXPECT_LT(gap, 1e-5 * std::abs(end_deflection(full)));
    EXPECT_LT(gap, 1e-3 * deflection_gap_after_cut);
  }
}

TEST(StepBudget, ASustainedBudgetStaysFiniteAndReachesTheLoadedShape) {
  // Every step stopped after 5 products (the block needs more in its first steps): the carried
  // remainder lets the run settle on the same static deflection.
  for (const TissueModelKind tier :
       {TissueModelKind::mass_point, TissueModelKind::corotational_fem}) {
    auto [clock, full, cut] = loaded_pair(5, tier);
    for (int k = 0; k < 150; ++k) {
      full.step(kDt);
      cut.step(kDt);
      ASSERT_TRUE(cut.finite()) << k;
    }
    EXPECT_GT(cut.solver_totals().budget_hits, 0);
    EXPECT_NEAR(end_deflection(cut), end_deflection(full), 0.02 * std::abs(end_deflection(full)));
  }
}

TEST(StepBudget, AnExpiredDeadlineStartsNoSleepingRetryButWakesTheFront) {
  // Both blocks fall asleep at rest, then a load wakes their free end: the run without a budget
  // redoes that step with a wider awake region; the one whose deadline has passed after one
  // product keeps its first attempt, reports it and wakes the front for the next step, so the
  // awake region grows even though no step has time for a retry.
  ImplicitSolverOptions sleeping;  // the defaults: region sleeping on
  auto clock = std::make_unique<VirtualClock>();
  ImplicitSolverOptions o = sleeping;
  o.step_budget = 1;
  o.cg_budget_min_iterations = 1;
  o.clock = clock->reader();
  MassPointModel full = clamped_block(sleeping), cut = clamped_block(o);
  for (int k = 0; k < 30; ++k) {
    full.step(kDt);
    cut.step(kDt);
  }
  ASSERT_TRUE(full.asleep());
  ASSERT_TRUE(cut.asleep());
  load_end(full, kLoad);
  load_end(cut, kLoad);
  const int touched = cut.awake_node_count();
  full.step(kDt);
  cut.step(kDt);
  ASSERT_GT(full.last_step_stats().sleep_retries, 0);
  EXPECT_EQ(cut.last_step_stats().sleep_retries, 0);
  EXPECT_TRUE(cut.last_step_stats().budget_hit);
  EXPECT_GT(cut.awake_node_count(), touched) << "the front is awake for the next step";
  for (int k = 0; k < 10; ++k) {
    cut.step(kDt);
    full.step(kDt);
    ASSERT_EQ(cut.last_step_stats().sleep_retries, 0) << k;
    ASSERT_TRUE(cut.finite()) << k;
  }
  EXPECT_EQ(cut.awake_node_count(), full.awake_node_count()) << "the front reached as far";
  clock->running = false;  // from here on the deadline never passes: 1 s to settle
  for (int k = 0; k < 250; ++k) {
    cut.step(kDt);
    full.step(kDt);
    ASSERT_TRUE(cut.finite()) << k;
  }
  EXPECT_NEAR(end_deflection(cut), end_deflection(full), 0.01 * std::abs(end_deflection(full)));
}

}  // namespace
}  // namespace hvss::tissue
