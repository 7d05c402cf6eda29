// The assembled Euler system (LinearisedSystem::assembled) and the sparse Cholesky preconditioner
// built from it (sparse_factor.h).

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "server/tissue/coarse_space.h"
#include "server/tissue/linearised_system.h"
#include "server/tissue/mass_point_model.h"
#include "server/tissue/model_builder.h"
#include "server/tissue/pcg.h"
#include "server/tissue/sparse_factor.h"
#include "tests/unit/tissue/tip_loaded_bar.h"
#include "tests/unit/tissue/tissue_test_util.h"

namespace hvss::tissue {
namespace {

constexpr double kDt = 2e-3;

// A clamped bar of the given tier with a small mass-point block bound onto it (bindings), so
// that every row family of the system appears: distance, area, volume, binding, corotational.
BuiltModel bound_bar(TissueModelKind kind) {
  BodySpec bar =
      testing::box_body("bar", 8, 3, 3, {0.08, 0.03, 0.03}, testing::soft_material(0.01));
  bar.model = kind;
  bar.fixed_nodes = testing::nodes_with_x_below(bar.mesh, 1e-9);
  BodySpec top = testing::box_body("top", 2, 2, 2, {0.02, 0.02, 0.02}, testing::soft_material(0.01),
                                   {0.05, 0.005, 0.02});
  const std::vector<Binding> bindings = testing::bind_inside(bar, 0, top, 1, 200);
  EXPECT_GT(bindings.size(), 0u);
  const std::vector<BodySpec> bodies{bar, top};
  return build_model(bodies, bindings);
}

// Strains the model (stretched edges: curvature terms; rotated elements) and moves it.
void perturb(BuiltModel& m, std::mt19937& rng) {
  for (std::size_t i = 0; i < m.state.position.size(); ++i) {
    if (m.state.fixed[i]) continue;
    m.state.position[i] += testing::random_vector(rng, 1e-3);
    m.state.velocity[i] = testing::random_vector(rng, 1e-2);
  }
}

// The Euler system at the model's state, with a contact stiffness on one node and, optionally,
// some nodes frozen (asleep) besides the fixed ones.
struct System {
  LinearisedSystem a;
  std::vector<std::uint8_t> frozen;
};
System euler_system(const BuiltModel& m, bool freeze_some) {
  System s;
  s.frozen.assign(m.state.fixed.begin(), m.state.fixed.end());
  if (freeze_some) {
    for (std::size_t i = 0; i < s.frozen.size(); i += 7) s.frozen[i] = 1;
  }
  const std::vector<ExternalStiffness> contact{
      {static_cast<int>(m.state.position.size() - 1),
       300 * Eigen::Vector3d(0, 0.6, 0.8) * Eigen::Vector3d(0, 0.6, 0.8).transpose(),
       m.state.position.back()}};
  std::vector<Eigen::Vector3d> f(m.state.position.size(), Eigen::Vector3d::Zero());
  s.a.linearise(m.constraints, m.state.position, m.state.velocity, m.state.mass, s.frozen,
                {1, kDt, kDt * kDt}, f, {}, contact);
  return s;
}

std::vector<Eigen::Vector3d> random_field(const std::vector<std::uint8_t>& frozen,
                                          std::mt19937& rng) {
  std::vector<Eigen::Vector3d> p(frozen.size(), Eigen::Vector3d::Zero());
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!frozen[i]) p[i] = testing::random_vector(rng, 1.0);
  }
  return p;
}

TEST(AssembledSystem, ProductEqualsTheMatrixFreeOneToRoundOff) {
  for (TissueModelKind kind : {TissueModelKind::mass_point, TissueModelKind::corotational_fem}) {
    for (bool freeze_some : {false, true}) {
      BuiltModel m = bound_bar(kind);
      std::mt19937 rng(3);
      perturb(m, rng);
      const System s = euler_system(m, freeze_some);
      const Eigen::SparseMatrix<double> a = s.a.assembled();
      const std::size_t n = m.state.position.size();
      ASSERT_EQ(a.rows(), static_cast<Eigen::Index>(3 * n));
      // Symmetric (both triangles stored).
      const Eigen::SparseMatrix<double> at = a.transpose();
      EXPECT_LT((a - at).norm(), 1e-12 * a.norm());
      for (int trial = 0; trial < 3; ++trial) {
        const auto p = random_field(s.frozen, rng);
        std::vector<Eigen::Vector3d> y(n);
        s.a.apply(p, y);
        const Eigen::Map<const Eigen::VectorXd> pv(p.data()->data(), 3 * n);
        const Eigen::VectorXd ya = a * pv;
        const Eigen::Map<const Eigen::VectorXd> yv(y.data()->data(), 3 * n);
        EXPECT_LT((ya - yv).norm(), 1e-12 * yv.norm())
            << "fem " << (kind == TissueModelKind::corotational_fem) << " frozen " << freeze_some;
      }
      // A frozen node's row is the unit row (decoupled), so the matrix is positive definite.
      for (std::size_t i = 0; i < n; ++i) {
        if (!s.frozen[i]) continue;
        const auto k = static_cast<Eigen::Index>(3 * i);
        EXPECT_EQ(a.coeff(k, k), 1.0);
        EXPECT_EQ(a.col(k).nonZeros(), 1);
      }
    }
  }
}

struct Solve {
  CgResult cg;
  std::vector<Eigen::Vector3d> x;
};

// PCG on the system with a tip load, from zero to 1e-10: the factor (if given) or the two-level
// preconditioner.
Solve solve(const BuiltModel& m, const System& s, const SparseFactor* factor) {
  const std::size_t n = m.state.position.size();
  std::vector<Eigen::Vector3d> b(n, Eigen::Vector3d::Zero()), x(n, Eigen::Vector3d::Zero());
  for (std::size_t i = 0; i < n; ++i) {
    if (s.frozen[i]) continue;
    if (m.state.position[i].x() > 0.075) b[i] = kDt * Eigen::Vector3d(0, 0, -0.01);
  }
  CoarseSpace coarse(m.constraints, m.state.position, s.frozen, 20, true);
  EXPECT_TRUE(coarse.refresh(s.a, m.state.position));
  const auto inv = s.a.inverse_block_diagonal();
  CgWorkspace ws;
  Solve out;
  out.cg = solve_pcg([&](auto p, auto y) { s.a.apply(p, y); },
                     [&](std::span<const Eigen::Vector3d> r, std::span<Eigen::Vector3d> z) {
                       if (factor) return factor->apply(r, z, s.frozen);
                       for (std::size_t i = 0; i < n; ++i) z[i] = inv[i] * r[i];
                       coarse.add_correction(r, z);
                     },
                     b, x, 1e-10, 2000, ws);
  out.x = x;
  return out;
}

double max_difference(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b,
                      double* norm) {
  double diff = 0;
  *norm = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff = std::max(diff, (a[i] - b[i]).norm());
    *norm = std::max(*norm, a[i].norm());
  }
  return diff;
}

// The factor of the system itself is its exact inverse: PCG converges in one product, to the
// two-level preconditioner's solution.
TEST(SparseFactor, FactorOfTheSystemSolvesItInOneIteration) {
  for (TissueModelKind kind : {TissueModelKind::mass_point, TissueModelKind::corotational_fem}) {
    BuiltModel m = bound_bar(kind);
    std::mt19937 rng(5);
    perturb(m, rng);
    const System s = euler_system(m, true);
    SparseFactor factor;
    ASSERT_TRUE(factor.refresh(s.a));
    EXPECT_GT(factor.factor_nonzeros(), 0);
    const Solve direct = solve(m, s, &factor);
    const Solve two_level = solve(m, s, nullptr);
    ASSERT_TRUE(direct.cg.converged);
    ASSERT_TRUE(two_level.cg.converged);
    EXPECT_LE(direct.cg.iterations, 2);
    double norm = 0;
    const double diff = max_difference(two_level.x, direct.x, &norm);
    EXPECT_LT(diff, 1e-7 * norm);
    // Frozen nodes stay exactly zero.
    for (std::size_t i = 0; i < s.frozen.size(); ++i) {
      if (s.frozen[i]) {
        EXPECT_EQ(direct.x[i], Eigen::Vector3d::Zero());
      }
    }
  }
}

// Lagged: the factor of the rest state, with another frozen mask, preconditions the strained
// system: the same solution as the two-level preconditioner to the tolerance, in fewer products.
TEST(SparseFactor, LaggedFactorStillSolvesExactlyInFewerIterations) {
  for (TissueModelKind kind : {TissueModelKind::mass_point, TissueModelKind::corotational_fem}) {
    BuiltModel m = bound_bar(kind);
    const System at_rest = euler_system(m, false);
    SparseFactor factor;
    ASSERT_TRUE(factor.refresh(at_rest.a));
    std::mt19937 rng(8);
    perturb(m, rng);
    const System s = euler_system(m, true);
    const Solve lagged = solve(m, s, &factor);
    const Solve two_level = solve(m, s, nullptr);
    ASSERT_TRUE(lagged.cg.converged);
    ASSERT_TRUE(two_level.cg.converged);
    double norm = 0;
    const double diff = max_difference(two_level.x, lagged.x, &norm);
    EXPECT_LT(diff, 1e-7 * norm);
    EXPECT_LT(lagged.cg.iterations, two_level.cg.iterations)
        << lagged.cg.iterations << " vs " << two_level.cg.iterations;
  }
}

// Whole model, FEM tier, region sleeping on (the active set changes: refactoring): the
// factor-preconditioned run follows the two-level run within the CG tolerance's effect and needs
// fewer CG iterations.
TEST(SparseFactor, ModelRunsAgreeWithTheTwoLevelPreconditioner) {
  const auto fem = TissueModelKind::corotational_fem;
  long it_two = 0, it_factor = 0;
  bool finite = true;
  const auto xt = testing::run_tip_loaded_bar(fem, ImplicitSolverOptions::Preconditioner::two_level,
                                              &it_two, &finite);
  const auto xf = testing::run_tip_loaded_bar(
      fem, ImplicitSolverOptions::Preconditioner::sparse_factor, &it_factor, &finite);
  EXPECT_TRUE(finite);
  const BodySpec ref = testing::tip_loaded_bar_body(fem);
  double diff = 0, displacement = 0;
  for (std::size_t i = 0; i < xt.size(); ++i) {
    diff = std::max(diff, (xt[i] - xf[i]).norm());
    displacement = std::max(displacement, (xt[i] - ref.mesh.points[i]).norm());
  }
  ASSERT_GT(displacement, 1e-4);
  EXPECT_LT(diff, 0.02 * displacement) << diff << " of " << displacement;
  EXPECT_LT(it_factor, it_two) << it_factor << " vs " << it_two;
}

}  // namespace
}  // namespace hvss::tissue
