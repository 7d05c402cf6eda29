// The two-level preconditioner (coarse_space.h) and implicit contact stiffness (node_state.h
// ExternalStiffness).

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <span>
#include <vector>

#include "server/tissue/coarse_space.h"
#include "server/tissue/linearised_system.h"
#include "server/tissue/mass_point_model.h"
#include "server/tissue/model_builder.h"
#include "server/tissue/pcg.h"
#include "tests/unit/tissue/tip_loaded_bar.h"
#include "tests/unit/tissue/tissue_test_util.h"

namespace hvss::tissue {
namespace {

constexpr double kDt = 2e-3;

// A kidney-class bar, 80 x 20 x 20 mm, clamped at x = 0, damped as the kidney scene.
BuiltModel clamped_bar() {
  BodySpec b = testing::box_body("bar", 16, 4, 4, {0.08, 0.02, 0.02}, testing::soft_material(0.01));
  b.fixed_nodes = testing::nodes_with_x_below(b.mesh, 1e-9);
  const std::vector<BodySpec> bodies{b};
  return build_model(bodies, {});
}

// Deforms the bar so that edges are stretched (curvature terms) and rows are not at rest.
void perturb(BuiltModel& m, std::mt19937& rng) {
  for (std::size_t i = 0; i < m.state.position.size(); ++i) {
    if (!m.state.fixed[i]) m.state.position[i] += testing::random_vector(rng, 4e-4);
  }
}

// max_i |a_i - b_i| over max_i |a_i|.
double relative_difference(std::span<const Eigen::Vector3d> a, std::span<const Eigen::Vector3d> b) {
  double diff = 0, norm = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff = std::max(diff, (a[i] - b[i]).norm());
    norm = std::max(norm, a[i].norm());
  }
  return diff / norm;
}

LinearisedSystem euler_system(const BuiltModel& m) {
  LinearisedSystem a;
  std::vector<Eigen::Vector3d> f(m.state.position.size(), Eigen::Vector3d::Zero());
  a.linearise(m.constraints, m.state.position, m.state.velocity, m.state.mass, m.state.fixed,
              {1, kDt, kDt * kDt}, f, {});
  return a;
}

TEST(CoarseSpace, AggregatesCoverEveryFreeNodeAndNoFixedOne) {
  const BuiltModel m = clamped_bar();
  const CoarseSpace c(m.constraints, m.state.position, m.state.fixed, 40, true);
  EXPECT_GE(c.aggregate_count(), 3);
  std::vector<int> size(c.aggregate_count(), 0);
  for (std::size_t i = 0; i < m.state.position.size(); ++i) {
    const int g = c.aggregate_of()[i];
    if (m.state.fixed[i]) {
      EXPECT_EQ(g, -1);
    } else {
      ASSERT_GE(g, 0);
      ASSERT_LT(g, c.aggregate_count());
      ++size[g];
    }
  }
  // Every aggregate can carry a rotation: at least 4 nodes (not all collinear in a tet mesh).
  for (int s : size) EXPECT_GE(s, 4);
  EXPECT_EQ(c.dofs(), 6 * c.aggregate_count());
}

// Two bars 1 mm apart, each clamped at x = 0 and not bound to each other (a jaw and a hand):
// aggregates grow on the mesh graph, so none holds nodes of both bars however close they lie, and
// each is connected through its own constraints.
TEST(CoarseSpace, AggregatesAreConnectedAndDoNotJoinPartsThatOnlyLieClose) {
  BodySpec upper =
      testing::box_body("upper", 16, 2, 2, {0.08, 0.01, 0.01}, testing::soft_material(0.01));
  BodySpec lower = testing::box_body("lower", 16, 2, 2, {0.08, 0.01, 0.01},
                                     testing::soft_material(0.01), {0, 0, -0.011});
  upper.fixed_nodes = testing::nodes_with_x_below(upper.mesh, 1e-9);
  lower.fixed_nodes = testing::nodes_with_x_below(lower.mesh, 1e-9);
  const std::vector<BodySpec> bodies{upper, lower};
  const BuiltModel m = build_model(bodies, {});
  const CoarseSpace c(m.constraints, m.state.position, m.state.fixed, 20, true);
  const std::size_t n = m.state.position.size();
  const auto first_lower = static_cast<std::size_t>(upper.mesh.points.size());
  ASSERT_GE(c.aggregate_count(), 4);
  std::vector<std::set<int>> neighbours(n);
  for (const DistanceConstraint& e : m.constraints.distance) {
    neighbours[e.nodes[0]].insert(static_cast<int>(e.nodes[1]));
    neighbours[e.nodes[1]].insert(static_cast<int>(e.nodes[0]));
  }
  for (int g = 0; g < c.aggregate_count(); ++g) {
    std::vector<int> members;
    for (std::size_t i = 0; i < n; ++i) {
      if (c.aggregate_of()[i] == g) members.push_back(static_cast<int>(i));
    }
    ASSERT_GE(members.size(), 4u) << g;
    const bool in_lower = static_cast<std::size_t>(members.front()) >= first_lower;
    for (int i : members) {
      EXPECT_EQ(static_cast<std::size_t>(i) >= first_lower, in_lower) << "aggregate " << g;
    }
    // Connected: a search from one member inside the aggregate reaches all of them.
    std::set<int> reached{members.front()};
    std::vector<int> stack{members.front()};
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      for (int j : neighbours[static_cast<std::size_t>(i)]) {
        if (c.aggregate_of()[static_cast<std::size_t>(j)] == g && reached.insert(j).second)
          stack.push_back(j);
      }
    }
    EXPECT_EQ(reached.size(), members.size()) << "aggregate " << g;
  }
}

// The coarse matrix is P^T A P: checked column by column against products A (P e_k), for a
// state at rest (no stretched edge, where the dropped curvature terms vanish).
TEST(CoarseSpace, GalerkinMatrixEqualsPTransposeAP) {
  for (bool rotations : {false, true}) {
    const BuiltModel m = clamped_bar();
    const LinearisedSystem a = euler_system(m);
    CoarseSpace c(m.constraints, m.state.position, m.state.fixed, 40, rotations);
    ASSERT_TRUE(c.refresh(a, m.state.position));
    const Eigen::MatrixXd ac(a.galerkin(c));
    const std::size_t n = m.state.position.size();
    const int per = c.per_aggregate();
    // Column k of P: the rigid motion k of one aggregate (translation t or rotation w x arm).
    auto column = [&](int k) {
      std::vector<Eigen::Vector3d> p(n, Eigen::Vector3d::Zero());
      const int g = k / per, d = k % per;
      for (std::size_t i = 0; i < n; ++i) {
        if (c.aggregate_of()[i] != g) continue;
        p[i] = d < 3 ? Eigen::Vector3d::Unit(d) : Eigen::Vector3d::Unit(d - 3).cross(c.arms()[i]);
      }
      return p;
    };
    double worst = 0, scale = ac.cwiseAbs().maxCoeff();
    std::vector<Eigen::Vector3d> y(n);
    for (int k = 0; k < c.dofs(); ++k) {
      const auto pk = column(k);
      a.apply(pk, y);
      for (int l = 0; l < c.dofs(); ++l) {
        const auto pl = column(l);
        double v = 0;
        for (std::size_t i = 0; i < n; ++i) v += pl[i].dot(y[i]);
        worst = std::max(worst, std::abs(v - ac(l, k)));
      }
    }
    EXPECT_LT(worst, 1e-9 * scale) << "rotations " << rotations;
  }
}

struct Solve {
  CgResult cg;
  std::vector<Eigen::Vector3d> x;
};

// The Euler system of the deformed bar with a point load at its tip, solved to a tight
// tolerance from zero with block-Jacobi, and with the two-level preconditioner.
Solve solve(const BuiltModel& m, const LinearisedSystem& a, const CoarseSpace* coarse) {
  const std::size_t n = m.state.position.size();
  std::vector<Eigen::Vector3d> b(n, Eigen::Vector3d::Zero()), x(n, Eigen::Vector3d::Zero());
  std::vector<Eigen::Vector3d> f(n, Eigen::Vector3d::Zero());
  m.constraints.add_forces(m.state.position, m.state.velocity, f);
  for (std::size_t i = 0; i < n; ++i) {
    if (m.state.fixed[i]) continue;
    b[i] = kDt * f[i];
    if (m.state.position[i].x() > 0.079) b[i] += kDt * Eigen::Vector3d(0, 0, -0.01);
  }
  CgWorkspace ws;
  const auto inv = a.inverse_block_diagonal();
  Solve out;
  out.cg = solve_pcg([&](auto p, auto y) { a.apply(p, y); },
                     [&](std::span<const Eigen::Vector3d> r, std::span<Eigen::Vector3d> z) {
                       for (std::size_t i = 0; i < n; ++i) z[i] = inv[i] * r[i];
                       if (coarse) coarse->add_correction(r, z);
                     },
                     b, x, 1e-10, 2000, ws);
  out.x = x;
  return out;
}

// The bar deformed by perturb() with `seed`, and its Euler system.
struct PerturbedBar {
  BuiltModel m;
  LinearisedSystem a;
};
PerturbedBar perturbed_bar(unsigned seed) {
  PerturbedBar out{clamped_bar(), {}};
  std::mt19937 rng(seed);
  perturb(out.m, rng);
  out.a = euler_system(out.m);
  return out;
}

TEST(CoarseSpace, TwoLevelSolvesTheSameSystemInFewerIterations) {
  const auto [m, a] = perturbed_bar(7);
  CoarseSpace coarse(m.constraints, m.state.position, m.state.fixed, 40, true);
  ASSERT_TRUE(coarse.refresh(a, m.state.position));
  const Solve jacobi = solve(m, a, nullptr);
  const Solve two_level = solve(m, a, &coarse);
  ASSERT_TRUE(jacobi.cg.converged);
  ASSERT_TRUE(two_level.cg.converged);
  EXPECT_LT(relative_difference(jacobi.x, two_level.x), 1e-7);
  // The coarse level takes the smooth, organ-wide error block-Jacobi carries one node layer per
  // product: on this 17-node-long bar it must save at least a quarter of the products (measured:
  // 137 -> 84 from zero to 1e-10).
  EXPECT_LT(4 * two_level.cg.iterations, 3 * jacobi.cg.iterations)
      << jacobi.cg.iterations << " vs " << two_level.cg.iterations;
}

// A refresh spread over five parts (the integrator's default) sums to the whole one: on the same
// system both corrections agree to rounding.
TEST(CoarseSpace, ARefreshInPartsEqualsTheWholeRefresh) {
  const auto [m, a] = perturbed_bar(5);
  std::mt19937 rng(6);
  CoarseSpace whole(m.constraints, m.state.position, m.state.fixed, 40, true);
  CoarseSpace parts(m.constraints, m.state.position, m.state.fixed, 40, true);
  ASSERT_TRUE(whole.refresh(a, m.state.position));
  parts.begin_refresh(m.state.position);
  EXPECT_TRUE(parts.refreshing());
  EXPECT_FALSE(parts.ready()) << "nothing in use until the refresh is finished";
  for (int part = 0; part < 5; ++part) parts.refresh_part(a, part, 5);
  ASSERT_TRUE(parts.finish_refresh());
  EXPECT_FALSE(parts.refreshing());
  const std::size_t n = m.state.position.size();
  std::vector<Eigen::Vector3d> r(n), z1(n, Eigen::Vector3d::Zero()), z2(n, Eigen::Vector3d::Zero());
  for (std::size_t i = 0; i < n; ++i) {
    r[i] = m.state.fixed[i] ? Eigen::Vector3d::Zero() : testing::random_vector(rng, 1.0);
  }
  whole.add_correction(r, z1);
  parts.add_correction(r, z2);
  EXPECT_LT(relative_difference(z1, z2), 1e-10);
}

// A lagged coarse matrix (refreshed at another state) still gives the exact solution: any SPD
// preconditioner keeps PCG exact.
TEST(CoarseSpace, LaggedCoarseMatrixStillSolvesExactly) {
  BuiltModel m = clamped_bar();
  const LinearisedSystem at_rest = euler_system(m);
  CoarseSpace coarse(m.constraints, m.state.position, m.state.fixed, 40, true);
  ASSERT_TRUE(coarse.refresh(at_rest, m.state.position));
  std::mt19937 rng(11);
  perturb(m, rng);
  const LinearisedSystem a = euler_system(m);
  const Solve jacobi = solve(m, a, nullptr);
  const Solve lagged = solve(m, a, &coarse);
  ASSERT_TRUE(lagged.cg.converged);
  EXPECT_LT(relative_difference(jacobi.x, lagged.x), 1e-7);
}

// Whole model: the two-level default and block-Jacobi follow the same trajectory within the CG
// tolerance's effect, and the two-level one needs fewer iterations in all.
TEST(CoarseSpace, ModelRunsAgreeBetweenPreconditioners) {
  long it_jacobi = 0, it_two = 0;
  bool finite = true;
  const auto xj = testing::run_tip_loaded_bar(TissueModelKind::mass_point,
                                              ImplicitSolverOptions::Preconditioner::block_jacobi,
                                              &it_jacobi, &finite);
  const auto xt = testing::run_tip_loaded_bar(TissueModelKind::mass_point,
                                              ImplicitSolverOptions::Preconditioner::two_level,
                                              &it_two, &finite);
  EXPECT_TRUE(finite);
  double diff = 0, displacement = 0;
  for (std::size_t i = 0; i < xj.size(); ++i) diff = std::max(diff, (xj[i] - xt[i]).norm());
  const BodySpec ref = testing::tip_loaded_bar_body(TissueModelKind::mass_point);
  for (std::size_t i = 0; i < xj.size(); ++i) {
    displacement = std::max(displacement, (xj[i] - ref.mesh.points[i]).norm());
  }
  ASSERT_GT(displacement, 1e-4);
  // Both stop at a relative residual of 1e-2: the trajectories agree to ~1 % of the motion.
  EXPECT_LT(diff, 0.02 * displacement) << diff << " of " << displacement;
  EXPECT_LT(it_two, it_jacobi);
}

// ExternalStiffness: a node held by an external spring f = -k (x - x0) given as (force, K) and
// re-evaluated every step settles where the spring and the tissue balance, exactly as the same
// spring given as a plain force does when it is stable, and without the plain force's chatter
// when k is far beyond the explicit limit of the node.
TEST(ExternalStiffness, StiffContactSettlesWherePlainForceChatters) {
  auto run = [](bool implicit_contact, double k, std::vector<double>* tip_z) {
    BodySpec b =
        testing::box_body("bar", 8, 2, 2, {0.04, 0.01, 0.01}, testing::soft_material(0.01));
    b.fixed_nodes = testing::nodes_with_x_below(b.mesh, 1e-9);
    MassPointModel model({b}, {}, IntegratorKind::implicit_euler);
    int tip = 0;
    for (int i = 0; i < model.node_count(); ++i) {
      if ((model.positions()[i] - Eigen::Vector3d(0.04, 0.01, 0.01)).norm() <
          (model.positions()[tip] - Eigen::Vector3d(0.04, 0.01, 0.01)).norm())
        tip = i;
    }
    // A rigid plane 1 mm below the tip's rest height pushes it up: penalty k * depth.
    const double plane = model.positions()[tip].z() - 0.001;
    const Eigen::Matrix3d kzz = k * Eigen::Vector3d::UnitZ() * Eigen::Vector3d::UnitZ().transpose();
    for (int s = 0; s < 400; ++s) {
      const double depth = plane - model.positions()[tip].z() + 0.002;  // plane raised 1 mm
      const Eigen::Vector3d f(0, 0, k * std::max(0.0, depth));
      if (implicit_contact && depth > 0) {
        model.set_external_force(tip, f, kzz);
      } else {
        model.set_external_force(tip, f);
      }
      model.step(kDt);
      tip_z->push_back(model.positions()[tip].z());
    }
    return model.finite();
  };
  std::vector<double> soft_plain, soft_implicit, stiff_plain, stiff_implicit;
  ASSERT_TRUE(run(false, 2, &soft_plain));
  ASSERT_TRUE(run(true, 2, &soft_implicit));
  // A soft contact: both settle at the same height.
  EXPECT_NEAR(soft_plain.back(), soft_implicit.back(), 1e-6);
  const double k_stiff = 3000;  // h^2 k / m_node ~ 1e3: far beyond explicit coupling
  run(false, k_stiff, &stiff_plain);
  ASSERT_TRUE(run(true, k_stiff, &stiff_implicit));
  auto spread = [](const std::vector<double>& z) {  // over the last 100 steps
    const auto [lo, hi] = std::minmax_element(z.end() - 100, z.end());
    return *hi - *lo;
  };
  EXPECT_LT(spread(stiff_implicit), 1e-6);
  // (Written so that a plain run that blows up to NaN also counts as chatter.)
  EXPECT_FALSE(spread(stiff_plain) < 100 * spread(stiff_implicit));
}

TEST(ExternalStiffness, ClearingAndPlainForcesDropTheStiffness) {
  BodySpec b = testing::box_body("bar", 2, 1, 1, {0.02, 0.01, 0.01}, testing::soft_material());
  b.fixed_nodes = testing::nodes_with_x_below(b.mesh, 1e-9);
  MassPointModel model({b}, {}, IntegratorKind::implicit_euler);
  const int node = model.node_count() - 1;
  const Eigen::Matrix3d k = 100 * Eigen::Matrix3d::Identity();
  model.set_external_force(node, Eigen::Vector3d::Zero(), k);
  for (int s = 0; s < 5; ++s) model.step(kDt);
  // Zero force and a stiffness about the current position: nothing moves.
  EXPECT_LT(model.velocities()[node].norm(), 1e-12);
  // A plain force replaces the load entirely: the node now accelerates freely along it.
  model.set_external_force(node, {0, 0, -0.01});
  model.step(kDt);
  const double dz_plain = model.velocities()[node].z();
  model.clear_external_forces();
  EXPECT_LT(dz_plain, 0);
}

}  // namespace
}  // namespace hvss::tissue
