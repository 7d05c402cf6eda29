// The implicit solve's absolute floor, sleeping and determinism (solver_options.h).

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "server/tissue/mass_point_model.h"
#include "tests/unit/tissue/tissue_test_util.h"

namespace hvss::tissue {
namespace {

constexpr double kDt = 2e-3;

// A 40 x 20 x 20 mm block clamped at x = 0, damped as the kidney scene (0.01 s).
MassPointModel clamped_block(ImplicitSolverOptions o = {}) {
  BodySpec b =
      testing::box_body("block", 4, 2, 2, {0.04, 0.02, 0.02}, testing::soft_material(0.01));
  b.fixed_nodes = testing::nodes_with_x_below(b.mesh, 1e-9);
  MassPointModel m({b}, {}, IntegratorKind::implicit_euler);
  m.set_solver_options(o);
  return m;
}

// The free end's far corner node.
int tip(const MassPointModel& m) {
  int best = 0;
  for (int i = 0; i < m.node_count(); ++i) {
    if ((m.positions()[i] - Eigen::Vector3d(0.04, 0.02, 0.02)).norm() <
        (m.positions()[best] - Eigen::Vector3d(0.04, 0.02, 0.02)).norm())
      best = i;
  }
  return best;
}

// Press the tip for 0.2 s, release for `rest_s`, press again 0.2 s; returns the final positions.
std::vector<Eigen::Vector3d> press_release_press(MassPointModel& m, double rest_s,
                                                 bool* slept = nullptr) {
  const int n = tip(m);
  auto run = [&](double seconds) {
    for (int k = 0; k < static_cast<int>(seconds / kDt + 0.5); ++k) {
      m.step(kDt);
      if (slept && m.asleep()) *slept = true;
    }
  };
  m.set_external_force(n, {0, 0, -0.05});
  run(0.2);
  m.clear_external_forces();
  run(rest_s);
  m.set_external_force(n, {0, 0, -0.05});
  run(0.2);
  return {m.positions().begin(), m.positions().end()};
}

TEST(TissueSolver, RestStepTakesNoIterationsWithTheAbsoluteFloor) {
  ImplicitSolverOptions o;
  o.sleeping = false;  // the floor alone
  MassPointModel m = clamped_block(o);
  for (int k = 0; k < 5; ++k) {
    m.step(kDt);
    EXPECT_EQ(m.last_step_stats().cg_iterations, 0) << "step " << k;
  }
  for (int i = 0; i < m.node_count(); ++i) {
    EXPECT_EQ(m.positions()[i], m.rest_positions()[i]) << i;  // dv = 0 exactly
  }
}

TEST(TissueSolver, FloorStillSolvesALoadedStep) {
  MassPointModel m = clamped_block();
  m.set_external_force(tip(m), {0, 0, -0.05});
  m.step(kDt);
  EXPECT_GT(m.last_step_stats().cg_iterations, 0);
  EXPECT_LT(m.positions()[tip(m)].z(), m.rest_positions()[tip(m)].z());
}

TEST(TissueSolver, SleepingSkipsARestingModelAndLoadsWakeIt) {
  MassPointModel m = clamped_block();
  for (int k = 0; k < 20; ++k) m.step(kDt);
  EXPECT_TRUE(m.asleep());
  EXPECT_TRUE(m.last_step_stats().asleep);
  m.set_external_force(tip(m), {0, 0, 0});  // same value: stays asleep
  EXPECT_TRUE(m.asleep());
  m.set_external_force(tip(m), {0, 0, -0.01});
  EXPECT_FALSE(m.asleep());
  m.step(kDt);
  EXPECT_FALSE(m.last_step_stats().asleep);
  EXPECT_NE(m.positions()[tip(m)], m.rest_positions()[tip(m)]);

  MassPointModel n = clamped_block();
  for (int k = 0; k < 20; ++k) n.step(kDt);
  ASSERT_TRUE(n.asleep());
  n.move_node(tip(n), n.positions()[tip(n)] + Eigen::Vector3d(0, 0, 1e-4));
  EXPECT_FALSE(n.asleep());
  n.set_gravity({0, 0, -9.81});
  n.step(kDt);
  EXPECT_FALSE(n.asleep());
}

// Sleeping freezes a model whose every node has |v| <= 1e-6 m/s and |f| <= 1e-6 N; the run with
// sleeping may then differ from the one without by what those residuals would still have moved.
// Documented tolerance: 1 um on a 40 mm block deflected by ~mm.
TEST(TissueSolver, SleepingChangesARunByLessThanTheDocumentedTolerance) {
  ImplicitSolverOptions awake;
  awake.sleeping = false;
  MassPointModel a = clamped_block(awake);
  MassPointModel b = clamped_block();
  bool slept = false;
  const auto pa = press_release_press(a, 3.0);
  const auto pb = press_release_press(b, 3.0, &slept);
  EXPECT_TRUE(slept) << "the block should have come to rest during the 3 s pause";
  double diff = 0, deflection = 0;
  for (std::size_t i = 0; i < pa.size(); ++i) {
    diff = std::max(diff, (pa[i] - pb[i]).norm());
    deflection = std::max(deflection, (pa[i] - a.rest_positions()[i]).norm());
  }
  EXPECT_LT(diff, 1e-6);
  EXPECT_GT(deflection, 1e-4);
}

TEST(TissueSolver, RunsAreBitwiseDeterministic) {
  MassPointModel a = clamped_block();
  MassPointModel b = clamped_block();
  const auto pa = press_release_press(a, 0.5);
  const auto pb = press_release_press(b, 0.5);
  for (std::size_t i = 0; i < pa.size(); ++i) EXPECT_EQ(pa[i], pb[i]) << i;
}

TEST(TissueSolver, WarmStartOrdersAgreeWithinTheCgTolerance) {
  std::vector<std::vector<Eigen::Vector3d>> out;
  for (int order : {0, 1, 2}) {
    ImplicitSolverOptions o;
    o.warm_start_order = order;
    o.cg_tolerance = 1e-8;
    MassPointModel m = clamped_block(o);
    out.push_back(press_release_press(m, 0.1));
  }
  for (std::size_t i = 0; i < out[0].size(); ++i) {
    EXPECT_LT((out[1][i] - out[0][i]).norm(), 1e-8);
    EXPECT_LT((out[2][i] - out[0][i]).norm(), 1e-8);
  }
}

}  // namespace
}  // namespace hvss::tissue
