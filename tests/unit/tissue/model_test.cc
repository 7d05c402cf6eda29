// The assembled model: masses, forces as the negative energy gradient, the implicit system's
// stiffness and damping products against finite differences, invariance to rigid motions.

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <numeric>
#include <random>

#include "server/tissue/linearised_system.h"
#include "server/tissue/mass_point_model.h"
#include "server/tissue/model_builder.h"
#include "tests/unit/tissue/block_diagonal_check.h"
#include "tests/unit/tissue/tissue_test_util.h"

namespace hvss::tissue {
namespace {

using testing::box_body;
using testing::random_vector;

// A kidney-like box with a small "tumour" box inside it, every tumour node bound to the kidney
// tetrahedron that contains it.
struct TwoBodies {
  std::vector<BodySpec> bodies;
  std::vector<Binding> bindings;
};

TwoBodies kidney_and_tumour(const Material& kidney, const Material& tumour) {
  TwoBodies s;
  s.bodies.push_back(box_body("kidney", 4, 3, 2, {0.04, 0.03, 0.02}, kidney));
  s.bodies.push_back(
      box_body("tumour", 2, 2, 2, {0.01, 0.01, 0.01}, tumour, {0.012, 0.011, 0.006}));
  const auto& k = s.bodies[0].mesh;
  const auto& t = s.bodies[1].mesh;
  for (std::size_t n = 0; n < t.points.size(); ++n) {
    for (std::size_t tet = 0; tet < k.tets.size(); ++tet) {
      Eigen::Vector4d w;
      if (testing::barycentric(k, static_cast<mesh::Index>(tet), t.points[n], w)) {
        s.bindings.push_back(
            {1, static_cast<mesh::Index>(n), 0, static_cast<mesh::Index>(tet), w, 50.0});
        break;
      }
    }
  }
  return s;
}

TEST(TissueModel, GlobalNumberingAndLumpedMasses) {
  auto s = kidney_and_tumour(testing::soft_material(), testing::soft_material());
  ASSERT_EQ(s.bindings.size(), 27u);
  MassPointModel m(s.bodies, s.bindings, IntegratorKind::implicit_euler);
  EXPECT_EQ(m.body_count(), 2);
  EXPECT_EQ(m.body_name(1), "tumour");
  EXPECT_EQ(m.node_count(0), 60);
  EXPECT_EQ(m.node_offset(1), 60);
  EXPECT_EQ(m.node_count(1), 27);
  EXPECT_EQ(m.node_count(), 87);
  const auto mass = m.masses();
  const double kidney_mass = std::accumulate(mass.begin(), mass.begin() + 60, 0.0);
  const double tumour_mass = std::accumulate(mass.begin() + 60, mass.end(), 0.0);
  EXPECT_NEAR(kidney_mass, 1050 * 0.04 * 0.03 * 0.02, 1e-12);
  EXPECT_NEAR(tumour_mass, 1050 * 1e-6, 1e-14);
  for (int i = 0; i < m.node_count(); ++i) EXPECT_EQ(m.positions()[i], m.rest_positions()[i]);
}

TEST(TissueModel, RejectsInconsistentInput) {
  auto s = kidney_and_tumour(testing::soft_material(), testing::soft_material());
  auto bad = s.bodies;
  bad[0].mesh.tets[0][0] = 1000;
  EXPECT_THROW(MassPointModel(bad, {}, IntegratorKind::verlet), std::invalid_argument);
  bad = s.bodies;
  bad[0].material.poisson_ratio = 0.5;
  EXPECT_THROW(MassPointModel(bad, {}, IntegratorKind::verlet), std::invalid_argument);
  auto bindings = s.bindings;
  bindings[0].target_tet = 100000;
  EXPECT_THROW(MassPointModel(s.bodies, bindings, IntegratorKind::verlet), std::invalid_argument);
  bad = s.bodies;
  bad[0].fixed_nodes = {-1};
  EXPECT_THROW(MassPointModel(bad, {}, IntegratorKind::verlet), std::invalid_argument);
}

// Perturbs every node of a model randomly (velocity zero).
void perturb(MassPointModel& m, std::mt19937& rng, double scale) {
  for (int i = 0; i < m.node_count(); ++i)
    m.move_node(i, m.positions()[i] + random_vector(rng, scale));
}

TEST(TissueModel, ForcesAreNegativeEnergyGradient) {
  auto s = kidney_and_tumour(testing::soft_material(), testing::stiff_material());
  MassPointModel m(s.bodies, s.bindings, IntegratorKind::verlet);
  std::mt19937 rng(7);
  perturb(m, rng, 2e-3);
  std::vector<Eigen::Vector3d> f(m.node_count());
  m.internal_forces(f);
  double scale = 0;
  for (const auto& fi : f) scale = std::max(scale, fi.norm());
  ASSERT_GT(scale, 0);
  const double h = 1e-7;
  for (int i = 0; i < m.node_count(); i += 3) {
    for (int d = 0; d < 3; ++d) {
      const Eigen::Vector3d x0 = m.positions()[i];
      Eigen::Vector3d xp = x0, xm = x0;
      xp[d] += h;
      xm[d] -= h;
      m.move_node(i, xp);
      const double ep = m.potential_energy();
      m.move_node(i, xm);
      const double em = m.potential_energy();
      m.move_node(i, x0);
      EXPECT_NEAR(f[i][d], -(ep - em) / (2 * h), 1e-5 * scale) << "node " << i << " dim " << d;
    }
  }
}

// The internal force of a built model at (x, v).
std::vector<Eigen::Vector3d> forces(const BuiltModel& b, std::span<const Eigen::Vector3d> x,
                                    std::span<const Eigen::Vector3d> v) {
  std::vector<Eigen::Vector3d> f(x.size(), Eigen::Vector3d::Zero());
  b.constraints.add_forces(x, v, f);
  return f;
}

// K p = -df/dx p and D p = -df/dv p by central differences along p.
std::vector<Eigen::Vector3d> fd_product(const BuiltModel& b, std::vector<Eigen::Vector3d> x,
                                        std::vector<Eigen::Vector3d> v,
                                        std::span<const Eigen::Vector3d> p, bool wrt_velocity,
                                        double h) {
  auto& y = wrt_velocity ? v : x;
  for (std::size_t i = 0; i < y.size(); ++i) y[i] += h * p[i];
  const auto fp = forces(b, x, v);
  for (std::size_t i = 0; i < y.size(); ++i) y[i] -= 2 * h * p[i];
  const auto fm = forces(b, x, v);
  std::vector<Eigen::Vector3d> out(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) out[i] = -(fp[i] - fm[i]) / (2 * h);
  return out;
}

std::vector<Eigen::Vector3d> product(const BuiltModel& b, std::span<const Eigen::Vector3d> x,
                                     std::span<const Eigen::Vector3d> v, SystemCoefficients coef,
                                     std::span<const Eigen::Vector3d> p) {
  LinearisedSystem sys;
  std::vector<Eigen::Vector3d> f(x.size(), Eigen::Vector3d::Zero()), y(x.size());
  sys.linearise(b.constraints, x, v, b.state.mass, b.state.fixed, coef, f, {});
  sys.apply(p, y);
  return y;
}

void expect_near_vectors(std::span<const Eigen::Vector3d> a, std::span<const Eigen::Vector3d> b,
                         double rel) {
  double scale = 0;
  for (const auto& x : a) scale = std::max(scale, x.norm());
  ASSERT_GT(scale, 0);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_LE((a[i] - b[i]).norm(), rel * scale) << "node " << i;
  }
}

std::vector<Eigen::Vector3d> random_field(std::mt19937& rng, std::size_t n, double scale) {
  std::vector<Eigen::Vector3d> p(n);
  for (auto& v : p) v = random_vector(rng, scale);
  return p;
}

TEST(TissueModel, StiffnessProductMatchesForceDerivativeAtRest) {
  // At rest every C = 0, so the Gauss-Newton stiffness is the exact Hessian.
  auto s = kidney_and_tumour(testing::soft_material(0.01), testing::stiff_material(0.01));
  const BuiltModel b = build_model(s.bodies, s.bindings);
  std::mt19937 rng(11);
  const auto p = random_field(rng, b.state.position.size(), 1.0);
  const auto& x = b.state.position;
  const auto v = random_field(rng, x.size(), 0.0);
  expect_near_vectors(product(b, x, v, {0, 0, 1}, p), fd_product(b, x, v, p, false, 1e-7), 1e-5);
}

TEST(TissueModel, StiffnessProductMatchesForceDerivativeForStretchedEdges) {
  // Distance constraints only, all stretched: Gauss-Newton + edge curvature is the exact Hessian.
  Material m = testing::soft_material();
  m.area_scale = 0;
  m.volume_scale = 0;
  std::vector<BodySpec> bodies = {box_body("b", 3, 2, 2, {0.03, 0.02, 0.02}, m)};
  const BuiltModel b = build_model(bodies, {});
  std::mt19937 rng(12);
  std::vector<Eigen::Vector3d> x = b.state.position;
  for (auto& xi : x) xi = 1.1 * xi + random_vector(rng, 1e-5);
  const auto v = random_field(rng, x.size(), 0.0);
  const auto p = random_field(rng, x.size(), 1.0);
  expect_near_vectors(product(b, x, v, {0, 0, 1}, p), fd_product(b, x, v, p, false, 1e-7), 1e-5);
}

TEST(TissueModel, DampingProductIsExactVelocityDerivative) {
  auto s = kidney_and_tumour(testing::soft_material(0.02), testing::stiff_material(0.01));
  const BuiltModel b = build_model(s.bodies, s.bindings);
  std::mt19937 rng(13);
  auto x = b.state.position;
  for (auto& xi : x) xi += random_vector(rng, 2e-3);
  const auto v = random_field(rng, x.size(), 0.1);
  const auto p = random_field(rng, x.size(), 1.0);
  expect_near_vectors(product(b, x, v, {0, 1, 0}, p), fd_product(b, x, v, p, true, 1e-4), 1e-7);
}

TEST(TissueModel, LinearisationForcesRightHandSideAndDiagonalAreConsistent) {
  auto s = kidney_and_tumour(testing::soft_material(0.01), testing::stiff_material(0.02));
  s.bodies[0].fixed_nodes = {0, 1, 2};
  const BuiltModel b = build_model(s.bodies, s.bindings);
  std::mt19937 rng(16);
  auto x = b.state.position;
  for (auto& xi : x) xi *= 1.02;
  for (auto& xi : x) xi += random_vector(rng, 1e-3);
  const auto v = random_field(rng, x.size(), 0.1);
  const std::size_t n = x.size();
  const SystemCoefficients coef{1, 2e-3, 4e-6};
  LinearisedSystem sys;
  std::vector<Eigen::Vector3d> f(n, Eigen::Vector3d::Zero()), kv(n, Eigen::Vector3d::Zero());
  sys.linearise(b.constraints, x, v, b.state.mass, b.state.fixed, coef, f, kv);
  // Same forces as the plain force pass.
  expect_near_vectors(forces(b, x, v), f, 1e-12);
  // K v of the right-hand side = the K product, on free nodes.
  auto k_v = product(b, x, v, {0, 0, 1}, v);
  for (std::size_t i = 0; i < n; ++i) {
    if (b.state.fixed[i]) {
      EXPECT_TRUE(kv[i].isZero());
    }
  }
  expect_near_vectors(k_v, kv, 1e-12);
  // The block diagonal is A's: A e_(i,d) restricted to node i.
  testing::expect_inverse_block_diagonal(sys, b.state.fixed, 7);
  // Fixed rows of A are zero.
  std::vector<Eigen::Vector3d> y(n);
  const auto p = random_field(rng, n, 1.0);
  sys.apply(p, y);
  for (std::size_t i = 0; i < n; ++i) {
    if (b.state.fixed[i]) {
      EXPECT_TRUE(y[i].isZero());
    }
  }
}

TEST(TissueModel, SystemIsSymmetricPositiveSemiDefiniteAwayFromRest) {
  auto s = kidney_and_tumour(testing::soft_material(0.01), testing::stiff_material(0.01));
  const BuiltModel b = build_model(s.bodies, s.bindings);
  std::mt19937 rng(14);
  auto x = b.state.position;
  for (auto& xi : x) xi += random_vector(rng, 3e-3);
  const auto v = random_field(rng, x.size(), 0.0);
  auto dot = [](std::span<const Eigen::Vector3d> a, std::span<const Eigen::Vector3d> c) {
    double d = 0;
    for (std::size_t i = 0; i < a.size(); ++i) d += a[i].dot(c[i]);
    return d;
  };
  for (int trial = 0; trial < 10; ++trial) {
    const auto p = random_field(rng, x.size(), 1.0);
    const auto q = random_field(rng, x.size(), 1.0);
    const auto kp = product(b, x, v, {0, 0, 1}, p);
    const auto kq = product(b, x, v, {0, 0, 1}, q);
    EXPECT_GE(dot(p, kp), 0);
    EXPECT_NEAR(dot(q, kp), dot(p, kq), 1e-9 * std::abs(dot(p, kp)));
  }
}

TEST(TissueModel, InternalForcesInvariantUnderRigidMotion) {
  // Tumour damping 0: the isotropic damping of a stretched zero-length binding spring acts along
  // the relative velocity, not along the offset, and so carries a (small) torque; every other
  // force is torque-free.
  auto s = kidney_and_tumour(testing::soft_material(0.01), testing::stiff_material(0));
  MassPointModel m(s.bodies, s.bindings, IntegratorKind::verlet);
  std::mt19937 rng(15);
  std::vector<Eigen::Vector3d> x(m.node_count()), v(m.node_count());
  for (int i = 0; i < m.node_count(); ++i) {
    x[i] = m.positions()[i] + random_vector(rng, 2e-3);
    v[i] = random_vector(rng, 0.05);
    m.move_node(i, x[i], v[i]);
  }
  std::vector<Eigen::Vector3d> f0(m.node_count()), f1(m.node_count());
  m.internal_forces(f0);
  // Internal forces carry no net force and no net torque.
  Eigen::Vector3d net = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
  double scale = 0;
  for (int i = 0; i < m.node_count(); ++i) {
    net += f0[i];
    torque += x[i].cross(f0[i]);
    scale = std::max(scale, f0[i].norm());
  }
  EXPECT_LE(net.norm(), 1e-9 * scale);
  EXPECT_LE(torque.norm(), 1e-9 * scale * 0.05);

  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(0.3, -0.2, 0.1);
  for (int i = 0; i < m.node_count(); ++i) m.move_node(i, r * x[i] + t, r * v[i]);
  m.internal_forces(f1);
  for (int i = 0; i < m.node_count(); ++i) {
    EXPECT_LE((f1[i] - r * f0[i]).norm(), 1e-8 * scale) << "node " << i;
  }
}

TEST(TissueModel, RestStateHasNoForceAndNoEnergy) {
  auto s = kidney_and_tumour(testing::soft_material(0.01), testing::stiff_material(0.01));
  MassPointModel m(s.bodies, s.bindings, IntegratorKind::verlet);
  std::vector<Eigen::Vector3d> f(m.node_count());
  m.internal_forces(f);
  for (const auto& fi : f) EXPECT_LE(fi.norm(), 1e-12);
  EXPECT_NEAR(m.potential_energy(), 0, 1e-18);
  EXPECT_EQ(m.kinetic_energy(), 0);
  EXPECT_TRUE(m.finite());
}

}  // namespace
}  // namespace hvss::tissue
