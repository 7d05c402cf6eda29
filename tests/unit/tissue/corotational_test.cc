// The corotational FEM tier (corotational_tet.h, rotation_extraction.h): the polar rotation, the
// force as the gradient of the energy, the stiffness as the derivative of the force, zero force
// under rigid motion, the patch test, a uniaxially stretched bar against E, and the tier inside
// the model (both preconditioners, contact stiffness, bindings, sleeping).

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/SVD>

#include <cmath>
#include <random>
#include <vector>

#include "server/tissue/coarse_space.h"
#include "server/tissue/corotational_tet.h"
#include "server/tissue/linearised_system.h"
#include "server/tissue/mass_point_model.h"
#include "server/tissue/material_calibration.h"
#include "server/tissue/model_builder.h"
#include "server/tissue/rotation_extraction.h"
#include "tests/unit/tissue/block_diagonal_check.h"
#include "tests/unit/tissue/tissue_test_util.h"

namespace hvss::tissue {
namespace {

Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n;
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
}

// A random deformation gradient: rotation times a symmetric stretch with eigenvalues in
// [1 - s, 1 + s].
Eigen::Matrix3d random_gradient(std::mt19937& rng, double s) {
  std::uniform_real_distribution<double> u(1 - s, 1 + s);
  const Eigen::Matrix3d v = random_rotation(rng);
  const Eigen::Vector3d l(u(rng), u(rng), u(rng));
  return random_rotation(rng) * v * l.asDiagonal() * v.transpose();
}

constexpr RotationExtraction kTight{1e-12, 60};

// Polar rotation by SVD (A = U S V^T, R = U V^T), the reference.
Eigen::Matrix3d svd_rotation(const Eigen::Matrix3d& a) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return svd.matrixU() * svd.matrixV().transpose();
}

TEST(RotationExtraction, MatchesThePolarDecompositionFromAnyStart) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Matrix3d a = random_gradient(rng, 0.5);
    WarmRotation q =
        trial % 2 ? WarmRotation() : WarmRotation(Eigen::Quaterniond(random_rotation(rng)));
    EXPECT_LT(extract_rotation(a, q, kTight), 60);
    const Eigen::Matrix3d r = q.r;
    EXPECT_LT((r - q.q.toRotationMatrix()).norm(), 1e-15);
    EXPECT_LT((r - svd_rotation(a)).norm(), 1e-9) << "trial " << trial;
    const Eigen::Matrix3d s = r.transpose() * a;
    EXPECT_LT((s - s.transpose()).norm(), 1e-8);
  }
}

TEST(RotationExtraction, WarmStartConvergesInFewIterations) {
  std::mt19937 rng(2);
  const Eigen::Matrix3d a = random_gradient(rng, 0.05);
  WarmRotation q;
  extract_rotation(a, q, kTight);
  // A small change of the deformation, as between two time steps.
  const Eigen::Matrix3d next = a + 1e-4 * random_gradient(rng, 0.1);
  EXPECT_LE(extract_rotation(next, q, kTight), 2);
  EXPECT_LT((q.r - svd_rotation(next)).norm(), 1e-11);
  // At the default tolerance (the simulation's): one update, and within it of the answer.
  q = WarmRotation();
  extract_rotation(a, q);
  EXPECT_EQ(extract_rotation(next, q), 1);
  EXPECT_LT((q.r - svd_rotation(next)).norm(), RotationExtraction{}.tolerance);
}

TEST(RotationExtraction, InvertedAndDegenerateGradientsGiveARotationNotNaN) {
  std::mt19937 rng(3);
  for (const Eigen::Matrix3d& a :
       {Eigen::Matrix3d(Eigen::Vector3d(1, 1, -0.5).asDiagonal()), Eigen::Matrix3d::Zero().eval(),
        Eigen::Matrix3d(Eigen::Vector3d(1, 0, 0).asDiagonal()),
        Eigen::Matrix3d(random_gradient(rng, 0.3) * Eigen::Vector3d(1, 1, -1).asDiagonal())}) {
    WarmRotation q;
    extract_rotation(a, q);
    const Eigen::Matrix3d r = q.r;
    ASSERT_TRUE(r.allFinite());
    EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(r.determinant(), 1, 1e-12);
  }
}

// One element of kidney-class material at a random deformed state.
struct Element {
  CorotationalTet tet;
  std::vector<Eigen::Vector3d> x;
};

Element random_element(std::mt19937& rng, double strain) {
  std::array<Eigen::Vector3d, 4> rest{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.004, 0, 0),
                                      Eigen::Vector3d(0, 0.004, 0), Eigen::Vector3d(0, 0, 0.004)};
  for (auto& p : rest) p += testing::random_vector(rng, 0.001);
  if (mesh::signed_volume(rest[0], rest[1], rest[2], rest[3]) < 0) std::swap(rest[2], rest[3]);
  const LameParameters l = lame_parameters(testing::soft_material());
  Element e{CorotationalTet::make({0, 1, 2, 3}, rest, l.mu, l.lambda, 0), {}};
  const Eigen::Matrix3d f = random_gradient(rng, strain);
  const Eigen::Vector3d t = testing::random_vector(rng, 0.01);
  for (const auto& p : rest) e.x.push_back(f * p + t);
  // A non-affine part too.
  for (auto& p : e.x) p += testing::random_vector(rng, 1e-4 * strain / 0.1);
  return e;
}

double energy_at(const CorotationalTet& t, const std::vector<Eigen::Vector3d>& x) {
  return t.evaluate(x).energy;
}

TEST(CorotationalTet, ForceIsMinusTheGradientOfTheEnergy) {
  std::mt19937 rng(4);
  const std::vector<Eigen::Vector3d> v(4, Eigen::Vector3d::Zero());
  for (int trial = 0; trial < 40; ++trial) {
    Element e = random_element(rng, 0.2);
    std::array<Eigen::Vector3d, 4> f;
    e.tet.forces(e.x, v, f);
    double scale = 0;
    for (const auto& fi : f) scale = std::max(scale, fi.norm());
    ASSERT_GT(scale, 0);
    const double h = 1e-8;
    for (int a = 0; a < 4; ++a) {
      for (int d = 0; d < 3; ++d) {
        const double x0 = e.x[a][d];
        e.x[a][d] = x0 + h;
        const double ep = energy_at(e.tet, e.x);
        e.x[a][d] = x0 - h;
        const double em = energy_at(e.tet, e.x);
        e.x[a][d] = x0;
        EXPECT_NEAR(f[a][d], -(ep - em) / (2 * h), 1e-5 * scale) << "trial " << trial;
      }
    }
  }
}

// The exact derivative of the force (rotation derivative included) against central differences
// of the force, at strained and rotated states.
TEST(CorotationalTet, ExactForceDifferentialMatchesFiniteDifferences) {
  std::mt19937 rng(5);
  const std::vector<Eigen::Vector3d> v(4, Eigen::Vector3d::Zero());
  for (int trial = 0; trial < 40; ++trial) {
    Element e = random_element(rng, 0.2);
    std::vector<Eigen::Vector3d> dx(4);
    for (auto& d : dx) d = testing::random_vector(rng, 1.0);
    std::array<Eigen::Vector3d, 4> df, fp, fm;
    e.tet.exact_force_differential(e.x, dx, df);
    const double h = 1e-7;
    std::vector<Eigen::Vector3d> xp = e.x, xm = e.x;
    for (int a = 0; a < 4; ++a) {
      xp[a] += h * dx[a];
      xm[a] -= h * dx[a];
    }
    e.tet.forces(xp, v, fp);
    e.tet.forces(xm, v, fm);
    double scale = 0;
    for (const auto& d : df) scale = std::max(scale, d.norm());
    for (int a = 0; a < 4; ++a) {
      EXPECT_LT((df[a] - (fp[a] - fm[a]) / (2 * h)).norm(), 1e-5 * scale) << "trial " << trial;
    }
  }
}

// The warped stiffness R K R^T the integrator uses is the exact derivative at a rotated,
// unstrained state, and within O(strain) of it otherwise.
TEST(CorotationalTet, WarpedStiffnessIsExactWhenRotatedAndCloseWhenStrained) {
  std::mt19937 rng(6);
  for (double strain : {0.0, 0.01, 0.1}) {
    double worst = 0;
    for (int trial = 0; trial < 20; ++trial) {
      Element e = random_element(rng, strain);
      if (strain == 0) {  // exactly rigid: no non-affine part
        const Eigen::Matrix3d r = random_rotation(rng);
        std::array<Eigen::Vector3d, 4> rest;
        const Eigen::Matrix3d dm_inv = (Eigen::Matrix3d() << e.tet.b[0].transpose(),
                                        e.tet.b[1].transpose(), e.tet.b[2].transpose())
                                           .finished();
        const Eigen::Matrix3d dm = dm_inv.inverse();
        rest[0].setZero();
        for (int j = 0; j < 3; ++j) rest[j + 1] = dm.col(j);
        for (int a = 0; a < 4; ++a) e.x[a] = r * rest[a] + Eigen::Vector3d(0.01, -0.02, 0.03);
      }
      // As a body at rest: each evaluation refines the cached rotation quadratically.
      for (int k = 0; k < 3; ++k) e.tet.evaluate(e.x);
      std::vector<Eigen::Vector3d> dx(4);
      for (auto& d : dx) d = testing::random_vector(rng, 1.0);
      std::array<Eigen::Vector3d, 4> exact, warped;
      e.tet.exact_force_differential(e.x, dx, exact);
      e.tet.warped_force_differential(e.x, dx, warped);
      double diff = 0, norm = 0;
      for (int a = 0; a < 4; ++a) {
        diff = std::max(diff, (exact[a] - warped[a]).norm());
        norm = std::max(norm, exact[a].norm());
      }
      worst = std::max(worst, diff / norm);
    }
    std::printf("strain %.2f: |warped - exact| / |exact| <= %.2e\n", strain, worst);
    if (strain == 0) {
      EXPECT_LT(worst, 1e-9);
    } else {
      // The gap is the stress times dR/dx: ~ (lambda / mu) strain (measured 4.7 strain at 0.01,
      // 2.9 strain at 0.1 for nu = 0.45).
      EXPECT_LT(worst, 8 * strain);
    }
  }
}

// A kidney-class block (5-tetrahedra cells) as a FEM body.
BodySpec fem_box(int nx, int ny, int nz, const Eigen::Vector3d& size, double damping_s = 0) {
  BodySpec b = testing::box_body("block", nx, ny, nz, size, testing::soft_material(damping_s));
  b.model = TissueModelKind::corotational_fem;
  return b;
}

double max_internal_force(const ConstraintSet& cs, std::span<const Eigen::Vector3d> x,
                          const std::vector<std::uint8_t>* interior_only = nullptr) {
  std::vector<Eigen::Vector3d> f(x.size(), Eigen::Vector3d::Zero());
  const std::vector<Eigen::Vector3d> v(x.size(), Eigen::Vector3d::Zero());
  cs.add_forces(x, v, f);
  double m = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (interior_only && !(*interior_only)[i]) continue;
    m = std::max(m, f[i].norm());
  }
  return m;
}

// The point of corotation: a rigidly rotated (and moved) body has no internal force and no
// energy, however large the rotation; the same body stretched by 1 % has.
TEST(CorotationalTet, RigidMotionGivesZeroForce) {
  const std::vector<BodySpec> bodies{fem_box(4, 3, 2, {0.04, 0.03, 0.02})};
  BuiltModel m = build_model(bodies, {});
  ASSERT_EQ(m.constraints.distance.size() + m.constraints.area.size() + m.constraints.volume.size(),
            0u);
  ASSERT_EQ(m.constraints.corotational.size(), bodies[0].mesh.tets.size());
  const std::vector<Eigen::Vector3d> rest = m.state.position;
  std::vector<Eigen::Vector3d> stretched = rest;
  for (auto& p : stretched) p.x() *= 1.01;
  const double reference = max_internal_force(m.constraints, stretched);
  ASSERT_GT(reference, 0);
  for (double angle : {0.1, 1.0, 3.0}) {
    const Eigen::Matrix3d r =
        Eigen::AngleAxisd(angle, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    std::vector<Eigen::Vector3d> x = rest;
    for (auto& p : x) p = r * p + Eigen::Vector3d(0.1, -0.2, 0.05);
    EXPECT_LT(max_internal_force(m.constraints, x), 1e-9 * reference) << "angle " << angle;
    EXPECT_LT(m.constraints.energy(x), 1e-18);
  }
}

// Patch test (the consistency of a finite element): under any affine deformation the interior
// nodes of an irregular mesh are in equilibrium, and the energy is the continuum energy of the
// deformation exactly. The Teschner network fails it on the same mesh (its interior nodes feel
// a net force: why its effective modulus is mesh-dependent, docs/RESULTS.md).
TEST(CorotationalTet, PassesThePatchTestOnAnIrregularMesh) {
  std::mt19937 rng(8);
  BodySpec fem = fem_box(5, 4, 3, {0.05, 0.04, 0.03});
  std::vector<std::uint8_t> interior(fem.mesh.points.size(), 0);
  for (std::size_t i = 0; i < fem.mesh.points.size(); ++i) {
    const Eigen::Vector3d& p = fem.mesh.points[i];
    const bool inside = p.x() > 1e-9 && p.x() < 0.05 - 1e-9 && p.y() > 1e-9 &&
                        p.y() < 0.04 - 1e-9 && p.z() > 1e-9 && p.z() < 0.03 - 1e-9;
    interior[i] = inside;
    if (inside) fem.mesh.points[i] += testing::random_vector(rng, 0.002);  // cells are 1 cm
  }
  BodySpec teschner = fem;
  teschner.model = TissueModelKind::mass_point;
  const std::vector<BodySpec> fem_bodies{fem}, teschner_bodies{teschner};
  BuiltModel a = build_model(fem_bodies, {});
  BuiltModel b = build_model(teschner_bodies, {});
  const LameParameters l = lame_parameters(fem.material);
  double volume = 0;
  for (const auto& t : a.constraints.corotational) volume += t.volume;
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Matrix3d stretch = Eigen::Matrix3d::Identity() + 0.01 * (trial + 1) * [&] {
      Eigen::Matrix3d e = Eigen::Matrix3d::Random();
      return Eigen::Matrix3d(0.5 * (e + e.transpose()));
    }();
    const Eigen::Matrix3d f = random_rotation(rng) * stretch;
    std::vector<Eigen::Vector3d> x = a.state.position;
    for (auto& p : x) p = f * p;
    std::vector<Eigen::Vector3d> all(x.size());
    const double fem_interior = max_internal_force(a.constraints, x, &interior);
    const double fem_all = max_internal_force(a.constraints, x);
    EXPECT_LT(fem_interior, 1e-9 * fem_all) << "trial " << trial;
    const Eigen::Matrix3d eps = stretch - Eigen::Matrix3d::Identity();
    const double continuum =
        volume * (l.mu * eps.squaredNorm() + 0.5 * l.lambda * eps.trace() * eps.trace());
    EXPECT_NEAR(a.constraints.energy(x), continuum, 1e-9 * continuum);
    EXPECT_GT(max_internal_force(b.constraints, x, &interior),
              1e-3 * max_internal_force(b.constraints, x));
  }
}

// Nodes of a mesh with x within tol of `at`.
std::vector<int> section(const mesh::TetMesh& m, double at, double tol = 1e-9) {
  std::vector<int> out;
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    if (std::abs(m.points[i].x() - at) <= tol) out.push_back(static_cast<int>(i));
  }
  return out;
}

// Quasi-static solve by implicit Euler with a very large step: each step is a Newton step on the
// equilibrium (the mass term M / h^2 vanishes), the warped stiffness as the tangent.
void solve_static(MassPointModel& model, int steps) {
  ImplicitSolverOptions o;
  o.cg_tolerance = 1e-10;
  o.cg_force_floor = 0;
  o.cg_max_iterations = 5000;
  o.sleeping = false;
  model.set_solver_options(o);
  for (int k = 0; k < steps; ++k) model.step(100.0);
}

// A bar 100 x 10 x 10 mm clamped at x = 0 and pulled at x = L by a uniform traction: in its
// middle (Saint-Venant) the stress is uniaxial, and strain = traction / E.
TEST(CorotationalTet, UniaxiallyStretchedBarMatchesYoungsModulus) {
  const double length = 0.1, width = 0.01, traction = 50;  // Pa: 0.5 % strain at E = 10 kPa
  BodySpec bar = fem_box(40, 4, 4, {length, width, width});
  bar.fixed_nodes = testing::nodes_with_x_below(bar.mesh, 1e-9);
  MassPointModel model({bar}, {}, IntegratorKind::implicit_euler);
  // Consistent nodal loads of a uniform traction on the end face: a third of each triangle's
  // share to each of its nodes.
  std::vector<Eigen::Vector3d> load(model.node_count(), Eigen::Vector3d::Zero());
  for (const auto& t : bar.surface) {
    const auto& p = bar.mesh.points;
    if (p[t[0]].x() < length - 1e-9 || p[t[1]].x() < length - 1e-9 || p[t[2]].x() < length - 1e-9) {
      continue;
    }
    const double area = 0.5 * (p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]]).norm();
    for (auto i : t) load[i].x() += traction * area / 3;
  }
  for (int i = 0; i < model.node_count(); ++i) model.set_external_force(i, load[i]);
  solve_static(model, 8);
  auto mean_u = [&](double at) {
    double u = 0;
    const auto nodes = section(bar.mesh, at);
    for (int i : nodes) u += model.positions()[i].x() - model.rest_positions()[i].x();
    return u / static_cast<double>(nodes.size());
  };
  const double strain = (mean_u(0.7 * length) - mean_u(0.3 * length)) / (0.4 * length);
  const double e_eff = traction / strain;
  std::printf("bar: effective E %.1f Pa (E = %.1f Pa)\n", e_eff, bar.material.youngs_modulus);
  EXPECT_NEAR(e_eff / bar.material.youngs_modulus, 1.0, 0.01);
  // Lateral contraction in the middle: nu.
  const auto mid = section(bar.mesh, 0.5 * length);
  double lateral = 0;
  int count = 0;
  for (int i : mid) {
    const Eigen::Vector3d r = model.rest_positions()[i];
    if (std::abs(r.y() - width) > 1e-9) continue;  // the y = width face
    lateral += model.positions()[i].y() - r.y();
    ++count;
  }
  ASSERT_GT(count, 0);
  // y = width moves by -nu strain (width - centre) relative to the centre line y = width / 2.
  double centre = 0;
  int centre_count = 0;
  for (int i : mid) {
    const Eigen::Vector3d r = model.rest_positions()[i];
    if (std::abs(r.y() - 0.5 * width) > 1e-9) continue;
    centre += model.positions()[i].y() - r.y();
    ++centre_count;
  }
  ASSERT_GT(centre_count, 0);
  const double nu_eff = -(lateral / count - centre / centre_count) / (0.5 * width) / strain;
  std::printf("bar: effective nu %.4f (nu = %.2f)\n", nu_eff, bar.material.poisson_ratio);
  EXPECT_NEAR(nu_eff, bar.material.poisson_ratio, 0.02);
}

// The FEM tier in the whole model: a FEM block with a mass-point block bound to it, a stiff
// contact load taken implicitly, both preconditioners: the same trajectory (within the CG
// tolerance), finite, and the model falls asleep once the load is held.
TEST(CorotationalTet, WorksInTheModelWithBindingsContactStiffnessSleepingAndBothPreconditioners) {
  auto run = [](ImplicitSolverOptions::Preconditioner pc, bool* slept) {
    BodySpec base = fem_box(8, 4, 4, {0.08, 0.04, 0.04}, 0.01);
    base.fixed_nodes = testing::nodes_with_x_below(base.mesh, 1e-9);
    BodySpec top = testing::box_body("top", 2, 2, 2, {0.02, 0.02, 0.02},
                                     testing::soft_material(0.01), {0.05, 0.01, 0.03});
    // Bind the top block's nodes that lie inside the base (z <= 0.04) to the base's tetrahedra.
    const std::vector<Binding> bindings = testing::bind_inside(base, 0, top, 1, 200);
    EXPECT_GT(bindings.size(), 0u);
    MassPointModel model({base, top}, bindings, IntegratorKind::implicit_euler);
    ImplicitSolverOptions o;
    o.preconditioner = pc;
    o.coarse_nodes_per_aggregate = 20;
    o.cg_tolerance = 1e-8;
    model.set_solver_options(o);
    int tip = model.node_offset(1);  // top block's highest node
    for (int i = model.node_offset(1); i < model.node_count(); ++i) {
      if (model.positions()[i].z() > model.positions()[tip].z()) tip = i;
    }
    const double k = 500;  // N/m, implicit
    const Eigen::Matrix3d stiffness =
        k * Eigen::Vector3d::UnitZ() * Eigen::Vector3d::UnitZ().transpose();
    // A spring-like contact load pulling the tip towards 3 mm below its rest position, set once
    // (f - K (x - x_rest)), so the model can come to rest under it.
    model.set_external_force(tip, Eigen::Vector3d(0, 0, -k * 0.003), stiffness);
    *slept = false;
    for (int step = 0; step < 3000 && !*slept; ++step) {
      model.step(2e-3);
      EXPECT_TRUE(model.finite());
      *slept = model.asleep();
    }
    return std::vector<Eigen::Vector3d>(model.positions().begin(), model.positions().end());
  };
  bool slept_a = false, slept_b = false;
  const auto a = run(ImplicitSolverOptions::Preconditioner::two_level, &slept_a);
  const auto b = run(ImplicitSolverOptions::Preconditioner::block_jacobi, &slept_b);
  EXPECT_TRUE(slept_a);
  EXPECT_TRUE(slept_b);
  double diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff = std::max(diff, (a[i] - b[i]).norm());
  EXPECT_LT(diff, 1e-6);  // m, on a ~1 mm deformation
}

// The coarse matrix of a FEM model is P^T A P (its six rank-one rows per element are the warped
// stiffness exactly), at a strained state.
TEST(CorotationalTet, GalerkinMatrixEqualsPTransposeAP) {
  const std::vector<BodySpec> bodies{[] {
    BodySpec b = fem_box(8, 3, 3, {0.08, 0.03, 0.03}, 0.01);
    b.fixed_nodes = testing::nodes_with_x_below(b.mesh, 1e-9);
    return b;
  }()};
  BuiltModel m = build_model(bodies, {});
  std::mt19937 rng(9);
  for (std::size_t i = 0; i < m.state.position.size(); ++i) {
    if (!m.state.fixed[i]) m.state.position[i] += testing::random_vector(rng, 5e-4);
  }
  LinearisedSystem a;
  std::vector<Eigen::Vector3d> f(m.state.position.size(), Eigen::Vector3d::Zero());
  a.linearise(m.constraints, m.state.position, m.state.velocity, m.state.mass, m.state.fixed,
              {1, 2e-3, 4e-6}, f, {});
  CoarseSpace c(m.constraints, m.state.position, m.state.fixed, 20, true);
  ASSERT_TRUE(c.refresh(a, m.state.position));
  const Eigen::MatrixXd ac(a.galerkin(c));
  const std::size_t n = m.state.position.size();
  const int per = c.per_aggregate();
  auto column = [&](int k) {
    std::vector<Eigen::Vector3d> p(n, Eigen::Vector3d::Zero());
    for (std::size_t i = 0; i < n; ++i) {
      if (c.aggregate_of()[i] != k / per) continue;
      const int d = k % per;
      p[i] = d < 3 ? Eigen::Vector3d::Unit(d) : Eigen::Vector3d::Unit(d - 3).cross(c.arms()[i]);
    }
    return p;
  };
  // Rows inside one aggregate are skipped by the Galerkin product (rigid-invariant for
  // translations; for rotations only up to the prestress, O(strain)): compare on translations.
  double worst = 0, scale = ac.cwiseAbs().maxCoeff();
  std::vector<Eigen::Vector3d> y(n);
  for (int k = 0; k < c.dofs(); ++k) {
    if (k % per >= 3) continue;
    a.apply(column(k), y);
    for (int l = 0; l < c.dofs(); ++l) {
      if (l % per >= 3) continue;
      const auto pl = column(l);
      double v = 0;
      for (std::size_t i = 0; i < n; ++i) v += pl[i].dot(y[i]);
      worst = std::max(worst, std::abs(v - ac(l, k)));
    }
  }
  EXPECT_LT(worst, 1e-9 * scale);
}

// The linearised system computes the tetrahedra four at a time (corotational_rows.h); it must
// agree with the element's own force and warped stiffness (corotational_tet.h): forces, K v, the
// product M + c_d D + c_k K and the block diagonal, over all elements and over a subset whose size
// is not a multiple of four (padding lanes), at a strained, rotated, moving state.
TEST(CorotationalTet, LinearisedSystemAgreesWithTheElementsOverAllAndPartialSets) {
  BodySpec body = fem_box(3, 3, 1, {0.03, 0.03, 0.01}, 0.02);
  // Fixed at the far end (x = 0.03), so that node 0, where padding lanes point, is free.
  for (std::size_t i = 0; i < body.mesh.points.size(); ++i) {
    if (body.mesh.points[i].x() > 0.03 - 1e-9)
      body.fixed_nodes.push_back(static_cast<mesh::Index>(i));
  }
  const std::vector<BodySpec> bodies{body};
  const BuiltModel m = build_model(bodies, {});
  const ConstraintSet& cs = m.constraints;
  const std::size_t n = m.state.position.size();
  ASSERT_FALSE(m.state.fixed[0]);
  std::mt19937 rng(21);
  const Eigen::Matrix3d turn = random_rotation(rng);
  std::vector<Eigen::Vector3d> x(n), v(n), p(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = turn * (1.03 * m.state.position[i]) + testing::random_vector(rng, 5e-4);
    v[i] = testing::random_vector(rng, 0.1);
    p[i] = m.state.fixed[i] ? Eigen::Vector3d::Zero() : testing::random_vector(rng, 1.0);
  }
  const SystemCoefficients coef{1, 2e-3, 4e-6};
  // Converge every element's warm rotation first: both sides update it again (to the default
  // 1e-4 rad tolerance), and from a converged start that update is ~1e-16, so they see the same R.
  for (const CorotationalTet& t : cs.corotational) {
    extract_rotation(t.deformation_gradient(x), t.warm, {1e-14, 200});
  }

  auto check = [&](const std::vector<int>& which) {
    SCOPED_TRACE(which.size());
    // The reference, element by element.
    std::vector<Eigen::Vector3d> f_ref(n, Eigen::Vector3d::Zero()), kv_ref = f_ref, y_ref = f_ref;
    for (int e : which) {
      const CorotationalTet& t = cs.corotational[static_cast<std::size_t>(e)];
      std::array<Eigen::Vector3d, 4> fe, kve, ke;
      t.forces(x, v, fe);
      t.warped_force_differential(x, v, kve);  // -K_w v
      t.warped_force_differential(x, p, ke);   // -K_w p
      for (int a = 0; a < 4; ++a) {
        const auto i = static_cast<std::size_t>(t.nodes[a]);
        f_ref[i] += fe[a];
        kv_ref[i] -= kve[a];
        y_ref[i] -= (coef.damping * t.damping + coef.stiffness) * ke[a];
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      y_ref[i] += m.state.mass[i] * p[i];
      if (m.state.fixed[i]) {
        y_ref[i].setZero();
        kv_ref[i].setZero();
      }
    }
    std::vector<int> nodes(n);
    for (std::size_t i = 0; i < n; ++i) nodes[i] = static_cast<int>(i);
    ActiveSet active;
    active.corotational = IndexList::of(which);
    active.nodes = IndexList::of(nodes);
    active.frozen = m.state.fixed;
    LinearisedSystem sys;
    std::vector<Eigen::Vector3d> f(n, Eigen::Vector3d::Zero()), kv = f, y(n);
    sys.linearise(cs, x, v, m.state.mass, active, coef, f, kv);
    sys.apply(p, y);
    double scale_f = 0, scale_kv = 0, scale_y = 0;
    for (std::size_t i = 0; i < n; ++i) {
      scale_f = std::max(scale_f, f_ref[i].norm());
      scale_kv = std::max(scale_kv, kv_ref[i].norm());
      scale_y = std::max(scale_y, y_ref[i].norm());
    }
    ASSERT_GT(scale_f, 0);
    ASSERT_GT(scale_kv, 0);
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_LE((f[i] - f_ref[i]).norm(), 1e-12 * scale_f) << "node " << i;
      EXPECT_LE((kv[i] - kv_ref[i]).norm(), 1e-12 * scale_kv) << "node " << i;
      EXPECT_LE((y[i] - y_ref[i]).norm(), 1e-12 * scale_y) << "node " << i;
    }
    testing::expect_inverse_block_diagonal(sys, m.state.fixed);
  };
  std::vector<int> all(cs.corotational.size()), some;
  for (std::size_t e = 0; e < all.size(); ++e) all[e] = static_cast<int>(e);
  for (std::size_t e = 0; e < all.size(); e += 3) some.push_back(static_cast<int>(e));
  if (some.size() % 4 == 0) some.pop_back();
  ASSERT_NE(all.size() % 4, 0u);  // both sets exercise a partly filled last pack
  check(all);
  check(some);
}

}  // namespace
}  // namespace hvss::tissue
