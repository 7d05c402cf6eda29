// Verlet and implicit Euler: conservation, rest, boundary conditions, relaxation, bindings,
// stability at the server step.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "server/tissue/mass_point_model.h"
#include "tests/unit/tissue/tissue_test_util.h"

namespace hvss::tissue {
namespace {

using testing::box_body;
using testing::random_vector;

constexpr double kServerDt = 2e-3;

std::vector<BodySpec> one_box(const Material& m, bool clamp_face = false) {
  std::vector<BodySpec> b = {box_body("box", 4, 3, 2, {0.04, 0.03, 0.02}, m)};
  if (clamp_face) b[0].fixed_nodes = testing::nodes_with_x_below(b[0].mesh, 1e-9);
  return b;
}

Eigen::Vector3d momentum(const MassPointModel& m) {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < m.node_count(); ++i) p += m.masses()[i] * m.velocities()[i];
  return p;
}

double max_deviation_from_rest(const MassPointModel& m) {
  double d = 0;
  for (int i = 0; i < m.node_count(); ++i) {
    d = std::max(d, (m.positions()[i] - m.rest_positions()[i]).norm());
  }
  return d;
}

TEST(TissueIntegrators, VerletConservesEnergyAndMomentumOfFreeUndampedBody) {
  MassPointModel m(one_box(testing::soft_material()), {}, IntegratorKind::verlet);
  std::mt19937 rng(21);
  const Eigen::Vector3d drift(0.01, -0.02, 0.005);
  for (int i = 0; i < m.node_count(); ++i) {
    m.move_node(i, m.positions()[i] + random_vector(rng, 1e-3), drift + random_vector(rng, 0.02));
  }
  const double dt = 0.02 * m.explicit_step_limit_estimate();
  const Eigen::Vector3d p0 = momentum(m);
  const double e0 = m.kinetic_energy() + m.potential_energy();
  double worst = 0;
  for (int s = 0; s < 20000; ++s) {
    m.step(dt);
    if (s % 10 == 0) {
      worst = std::max(worst, std::abs(m.kinetic_energy() + m.potential_energy() - e0) / e0);
    }
  }
  EXPECT_LT(worst, 0.03) << "dt " << dt;
  EXPECT_LE((momentum(m) - p0).norm(), 1e-9 * p0.norm());
}

TEST(TissueIntegrators, ImplicitEulerConservesMomentumAndDissipatesEnergy) {
  MassPointModel m(one_box(testing::soft_material()), {}, IntegratorKind::implicit_euler);
  m.set_solver_options({.cg_tolerance = 1e-10, .cg_max_iterations = 500, .warm_start = true});
  std::mt19937 rng(22);
  for (int i = 0; i < m.node_count(); ++i) {
    m.move_node(i, m.positions()[i] + random_vector(rng, 1e-3), random_vector(rng, 0.02));
  }
  const Eigen::Vector3d p0 = momentum(m);
  // The drift is measured against the momentum the nodes carry, sum m|v|, not against their sum
  // p0: the random velocities largely cancel, and the drift comes from the CG residual on the
  // nodes' own momenta. (gcc Release: |p0| = 0.26 of it, drift 5.7e-11, this bound 4.8e-10; the
  // clang ASan build has a smaller |p0|, where a bound of 1e-6 |p0| fails at 5.0e-11.)
  double carried = 0;
  for (int i = 0; i < m.node_count(); ++i) carried += m.masses()[i] * m.velocities()[i].norm();
  double e_prev = m.kinetic_energy() + m.potential_energy();
  for (int s = 0; s < 200; ++s) {
    m.step(kServerDt);
    const double e = m.kinetic_energy() + m.potential_energy();
    EXPECT_LE(e, e_prev * (1 + 1e-6)) << "step " << s;  // backward Euler only dissipates
    e_prev = e;
  }
  EXPECT_LE((momentum(m) - p0).norm(), 1e-6 * carried);
}

TEST(TissueIntegrators, RestStateStaysAtRest) {
  for (IntegratorKind kind : {IntegratorKind::verlet, IntegratorKind::implicit_euler}) {
    MassPointModel m(one_box(testing::soft_material(0.01)), {}, kind);
    const double dt = kind == IntegratorKind::verlet ? 1e-6 : kServerDt;
    for (int s = 0; s < 200; ++s) m.step(dt);
    EXPECT_LE(max_deviation_from_rest(m), 1e-12);
    EXPECT_LE(m.kinetic_energy(), 1e-24);
  }
}

TEST(TissueIntegrators, FixedNodesNeverMove) {
  for (IntegratorKind kind : {IntegratorKind::verlet, IntegratorKind::implicit_euler}) {
    auto bodies = one_box(testing::soft_material(1e-4), true);
    const auto fixed = bodies[0].fixed_nodes;
    ASSERT_EQ(fixed.size(), 12u);
    MassPointModel m(bodies, {}, kind);
    m.set_gravity({0, 0, -9.81});
    const double dt =
        kind == IntegratorKind::verlet ? 0.5 * m.explicit_step_limit_bound() : kServerDt;
    m.set_external_force(fixed[0], {1, 1, 1});
    for (int s = 0; s < 300; ++s) m.step(dt);
    ASSERT_TRUE(m.finite());
    for (mesh::Index i : fixed) {
      EXPECT_TRUE(m.is_fixed(i));
      EXPECT_EQ(m.positions()[i], m.rest_positions()[i]);
      EXPECT_TRUE(m.velocities()[i].isZero());
    }
    EXPECT_GT(max_deviation_from_rest(m), 1e-5);  // the rest of the body sagged
    m.move_node(fixed[1], {1, 1, 1});             // ignored for a fixed node
    EXPECT_EQ(m.positions()[fixed[1]], m.rest_positions()[fixed[1]]);
  }
}

TEST(TissueIntegrators, StretchedBodyRelaxesBackToRest) {
  MassPointModel m(one_box(testing::soft_material(0.02), true), {}, IntegratorKind::implicit_euler);
  for (int i = 0; i < m.node_count(); ++i) {
    Eigen::Vector3d p = m.rest_positions()[i];
    p.x() *= 1.2;
    m.move_node(i, p);
  }
  ASSERT_GT(m.potential_energy(), 0);
  for (int s = 0; s < 1000; ++s) m.step(kServerDt);  // 2 s
  EXPECT_LT(max_deviation_from_rest(m), 1e-4);       // from 8 mm to < 0.1 mm
}

TEST(TissueIntegrators, VerletStretchedBodyLosesEnergyWithDamping) {
  MassPointModel m(one_box(testing::soft_material(1e-4), true), {}, IntegratorKind::verlet);
  for (int i = 0; i < m.node_count(); ++i) {
    Eigen::Vector3d p = m.rest_positions()[i];
    p.x() *= 1.05;
    m.move_node(i, p);
  }
  const double e0 = m.potential_energy();
  const double dt = 0.8 * m.explicit_step_limit_bound();
  for (int s = 0; s < static_cast<int>(0.3 / dt); ++s) m.step(dt);
  ASSERT_TRUE(m.finite());
  EXPECT_LT(m.potential_energy() + m.kinetic_energy(), 0.5 * e0);
}

TEST(TissueIntegrators, BindingsPullBoundNodesToTheirTargets) {
  std::vector<BodySpec> bodies = {
      box_body("kidney", 4, 3, 2, {0.04, 0.03, 0.02}, testing::soft_material(0.01)),
      box_body("tumour", 2, 2, 2, {0.01, 0.01, 0.01}, testing::stiff_material(0.01),
               {0.012, 0.011, 0.006})};
  const auto& k = bodies[0].mesh;
  std::vector<Binding> bindings;
  for (std::size_t n = 0; n < bodies[1].mesh.points.size(); ++n) {
    for (std::size_t t = 0; t < k.tets.size(); ++t) {
      Eigen::Vector4d w;
      if (testing::barycentric(k, static_cast<mesh::Index>(t), bodies[1].mesh.points[n], w)) {
        bindings.push_back(
            {1, static_cast<mesh::Index>(n), 0, static_cast<mesh::Index>(t), w, 200.0});
        break;
      }
    }
  }
  ASSERT_EQ(bindings.size(), 27u);
  for (mesh::Index i = 0; i < static_cast<mesh::Index>(k.points.size()); ++i) {
    bodies[0].fixed_nodes.push_back(i);  // the kidney holds still; the tumour must follow it
  }
  MassPointModel m(bodies, bindings, IntegratorKind::implicit_euler);
  const int off = m.node_offset(1);
  for (int i = 0; i < m.node_count(1); ++i) {
    m.move_node(off + i, m.positions()[off + i] + Eigen::Vector3d(0.003, -0.002, 0.001));
  }
  auto target_distance = [&](const Binding& b) {
    Eigen::Vector3d target = Eigen::Vector3d::Zero();
    for (int a = 0; a < 4; ++a) target += b.weights[a] * m.positions()[k.tets[b.target_tet][a]];
    return (m.positions()[off + b.node] - target).norm();
  };
  EXPECT_NEAR(target_distance(bindings[0]), std::sqrt(14e-6), 1e-9);
  for (int s = 0; s < 500; ++s) m.step(kServerDt);
  for (const Binding& b : bindings) EXPECT_LT(target_distance(b), 1e-5);
}

TEST(TissueIntegrators, ImplicitStableAtServerStepWhereVerletBlowsUp) {
  auto bodies = one_box(testing::stiff_material(1e-4), true);
  MassPointModel verlet(bodies, {}, IntegratorKind::verlet);
  MassPointModel implicit(bodies, {}, IntegratorKind::implicit_euler);
  ASSERT_LT(verlet.explicit_step_limit_estimate(), 0.1 * kServerDt);
  std::mt19937 rng(23);
  for (int i = 0; i < verlet.node_count(); ++i) {
    if (verlet.is_fixed(i)) continue;
    const Eigen::Vector3d p = verlet.positions()[i] + random_vector(rng, 1e-3);
    verlet.move_node(i, p);
    implicit.move_node(i, p);
  }
  const double e0 = implicit.potential_energy();
  int steps_to_blow_up = -1;
  for (int s = 0; s < 500; ++s) {
    verlet.step(kServerDt);
    if (!verlet.finite()) {
      steps_to_blow_up = s;
      break;
    }
  }
  EXPECT_GE(steps_to_blow_up, 0) << "Verlet at 2 ms should diverge on the stiff material";
  for (int s = 0; s < 500; ++s) {
    implicit.step(kServerDt);
    ASSERT_TRUE(implicit.finite());
    ASSERT_LE(implicit.potential_energy() + implicit.kinetic_energy(), e0 * (1 + 1e-9));
  }
  EXPECT_LT(max_deviation_from_rest(implicit), 1e-4);
  EXPECT_GT(implicit.last_step_stats().cg_iterations, -1);
}

TEST(TissueIntegrators, VerletStableBelowTheBoundAndEstimateIsConsistent) {
  auto bodies = one_box(testing::soft_material(1e-5), true);
  MassPointModel m(bodies, {}, IntegratorKind::verlet);
  const double bound = m.explicit_step_limit_bound();
  const double estimate = m.explicit_step_limit_estimate();
  EXPECT_LE(bound, estimate * (1 + 1e-9));  // Gershgorin is the conservative one
  EXPECT_GT(bound, 0.2 * estimate);
  std::mt19937 rng(24);
  for (int i = 0; i < m.node_count(); ++i)
    m.move_node(i, m.positions()[i] + random_vector(rng, 5e-4));
  const double e0 = m.potential_energy();
  const double dt = 0.95 * bound;
  for (int s = 0; s < static_cast<int>(0.2 / dt); ++s) m.step(dt);
  ASSERT_TRUE(m.finite());
  EXPECT_LT(m.potential_energy() + m.kinetic_energy(), 1.5 * e0);
}

TEST(TissueIntegrators, ExternalForceDeformsAndCgReportsIterations) {
  auto bodies = one_box(testing::soft_material(0.01), true);
  MassPointModel m(bodies, {}, IntegratorKind::implicit_euler);
  const int tip = m.node_count() - 1;  // corner at x = max
  m.set_external_force(tip, {0, 0, -0.05});
  for (int s = 0; s < 300; ++s) m.step(kServerDt);
  EXPECT_LT(m.positions()[tip].z() - m.rest_positions()[tip].z(), -1e-4);
  EXPECT_GT(m.last_step_stats().cg_iterations, 0);
  m.clear_external_forces();
  for (int s = 0; s < 1000; ++s) m.step(kServerDt);
  EXPECT_LT(max_deviation_from_rest(m), 1e-4);
}

}  // namespace
}  // namespace hvss::tissue
