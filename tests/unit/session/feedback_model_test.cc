// server/session/feedback_model.h: the local contact model's stiffness is the force method's own
// local stiffness (least-squares secant over the tool's motion), symmetric, positive
// semidefinite and within the device's limits.
#include <gtest/gtest.h>

#include "server/session/feedback_model.h"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <random>

namespace hvss::session {
namespace {

const Eigen::Vector3d kDevice{1860.0, 2350.0, 1480.0};

// A force field f(x) = f0 + K_true (x - x0), K_true = -S_true, sampled along a wandering path.
struct Field {
  Eigen::Matrix3d s_true;
  Eigen::Vector3d x0{0.025, 0.005, 0.022};
  Eigen::Vector3d f0{0, 0, 0.5};
  loop::StepResult at(const Eigen::Vector3d& x) const {
    loop::StepResult r;
    r.tool = x;
    r.contact = true;
    r.force = f0 - s_true * (x - x0);
    return r;
  }
};

// Feeds `steps` steps of a random walk (10 um per axis per step) around x0; returns the estimate.
Eigen::Matrix3d run(ContactStiffnessEstimator& est, const Field& field, int steps,
                    double step_m = 1e-5, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, step_m);
  Eigen::Vector3d x = field.x0;
  Eigen::Matrix3d s = Eigen::Matrix3d::Zero();
  for (int i = 0; i < steps; ++i) {
    s = est.update(field.at(x));
    x += Eigen::Vector3d(n(rng), n(rng), n(rng));
  }
  return s;
}

bool within_device(const Eigen::Matrix3d& s) {
  const Eigen::Vector3d w = kDevice.cwiseSqrt().cwiseInverse();
  const Eigen::Matrix3d m = w.asDiagonal() * s * w.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m);
  return eig.eigenvalues().minCoeff() >= -1e-9 && eig.eigenvalues().maxCoeff() <= 1 + 1e-9;
}

TEST(ContactStiffness, RecoversANormalSpringFromMotion) {
  Field field;
  field.s_true = 800.0 * Eigen::Vector3d::UnitZ() * Eigen::Vector3d::UnitZ().transpose();
  ContactStiffnessEstimator est;  // prior 300 N/m: the data must win over it
  const Eigen::Matrix3d s = run(est, field, 400);
  // Within 2 %: the ridge towards the 300 N/m prior biases it by ~1.6 % at this speed.
  EXPECT_NEAR(s(2, 2), 800.0, 16.0);
  EXPECT_NEAR(s(0, 0), 0.0, 16.0);
  EXPECT_NEAR(s(0, 2), 0.0, 16.0);
  EXPECT_TRUE(s.isApprox(s.transpose()));
}

TEST(ContactStiffness, RecoversAnIsotropicSpringBed) {
  // Zero-length springs (the insert-spring force): dF/dx = -k N I.
  Field field;
  field.s_true = 1200.0 * Eigen::Matrix3d::Identity();
  ContactStiffnessEstimator est;
  const Eigen::Matrix3d s = run(est, field, 400);
  EXPECT_TRUE(s.isApprox(field.s_true, 0.03)) << s;
}

TEST(ContactStiffness, AsymmetricJacobianIsSymmetrised) {
  // A drag-like field whose Jacobian has an antisymmetric part (which can inject energy).
  Field field;
  field.s_true << 900, 300, 0, -300, 900, 0, 0, 0, 900;
  ContactStiffnessEstimator est;
  const Eigen::Matrix3d s = run(est, field, 400);
  EXPECT_NEAR(s(0, 1), 0.0, 18.0);
  EXPECT_NEAR(s(1, 0), 0.0, 18.0);
  EXPECT_NEAR(s(0, 0), 900.0, 18.0);
  EXPECT_EQ(s, s.transpose());
}

TEST(ContactStiffness, TooStiffIsClampedToTheDeviceLimitOfEachDirection) {
  for (int axis = 0; axis < 3; ++axis) {
    Field field;
    const Eigen::Vector3d n = Eigen::Vector3d::Unit(axis);
    field.s_true = 5000.0 * n * n.transpose();
    field.f0 = 0.5 * n;
    ContactStiffnessEstimator est;
    const Eigen::Matrix3d s = run(est, field, 400);
    EXPECT_NEAR(s(axis, axis), kDevice[axis], 1e-3 * kDevice[axis]) << axis;
    EXPECT_TRUE(within_device(s)) << s;
  }
}

TEST(ContactStiffness, ObliqueStiffContactStaysWithinTheDeviceEverywhere) {
  Field field;
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, 0.5, 0.8).normalized();
  field.s_true = 1e5 * n * n.transpose();
  field.f0 = 0.5 * n;
  ContactStiffnessEstimator est;
  const Eigen::Matrix3d s = run(est, field, 400);
  EXPECT_TRUE(within_device(s)) << s;
  // Rank one along n, at the limit 1 / (n^T D^-1 n) for that direction.
  const double limit = 1.0 / n.dot(kDevice.cwiseInverse().asDiagonal() * n);
  EXPECT_NEAR(n.dot(s * n), limit, 1e-3 * limit);
  EXPECT_GT(limit, kDevice.minCoeff());
  EXPECT_LT(limit, kDevice.maxCoeff());
}

TEST(ContactStiffness, NegativeStiffnessIsProjectedToZero) {
  // The force falls while the tool presses in (e.g. tissue relaxing faster than the press): a
  // negative spring would be unstable on the device.
  Field field;
  field.s_true = -600.0 * Eigen::Vector3d::UnitZ() * Eigen::Vector3d::UnitZ().transpose();
  ContactStiffnessEstimator est;
  const Eigen::Matrix3d s = run(est, field, 400);
  EXPECT_TRUE(within_device(s)) << s;
  EXPECT_NEAR(s(2, 2), 0.0, 1e-6);
}

TEST(ContactStiffness, NoMotionGivesThePriorAlongTheNormal) {
  ContactStiffnessSettings settings;
  settings.prior_n_per_m = 300;
  ContactStiffnessEstimator est(settings);
  loop::StepResult r;
  r.contact = true;
  r.tool = {0.01, 0.0, 0.02};
  const Eigen::Vector3d n = Eigen::Vector3d(1, 0, 1).normalized();
  Eigen::Matrix3d s;
  for (int i = 0; i < 50; ++i) {
    r.force = (0.2 + 0.01 * i) * n;  // force changes with the tool at rest: no information
    s = est.update(r);
  }
  EXPECT_TRUE(s.isApprox(300.0 * n * n.transpose(), 1e-9)) << s;
}

TEST(ContactStiffness, HeldStillKeepsWhatMotionMeasured) {
  Field field;
  field.s_true = 800.0 * Eigen::Vector3d::UnitZ() * Eigen::Vector3d::UnitZ().transpose();
  ContactStiffnessEstimator est;
  run(est, field, 400);
  const Eigen::Vector3d x = field.x0 + Eigen::Vector3d(0, 0, -1e-4);
  Eigen::Matrix3d s;
  for (int i = 0; i < 1000; ++i) s = est.update(field.at(x));  // forgetting is by distance
  EXPECT_NEAR(s(2, 2), 800.0, 16.0);
}

TEST(ContactStiffness, LosingContactResetsToThePrior) {
  Field field;
  field.s_true = 800.0 * Eigen::Vector3d::UnitZ() * Eigen::Vector3d::UnitZ().transpose();
  ContactStiffnessEstimator est;
  run(est, field, 400);
  loop::StepResult free;
  free.tool = field.x0;
  EXPECT_TRUE(est.update(free).isZero());
  const Eigen::Matrix3d s = est.update(field.at(field.x0));
  EXPECT_NEAR(s(2, 2), 300.0, 1e-6);  // the prior again
}

TEST(ContactStiffness, ProjectionKeepsWhatIsAlreadyInside) {
  Eigen::Matrix3d s;
  s << 800, 100, 0, 100, 900, 50, 0, 50, 700;
  EXPECT_TRUE(project_to_device(s, kDevice).isApprox(s, 1e-12));
}

// StiffnessSource::method: a force method that reports its tangent
// (loop::StepResult::tool_stiffness) is used as reported, symmetrised and projected; without one
// the secant estimate is the fallback.
TEST(ContactStiffness, UsesTheForceMethodsOwnStiffnessWhenReported) {
  Field field;
  field.s_true = 800.0 * Eigen::Vector3d::UnitZ() * Eigen::Vector3d::UnitZ().transpose();
  ContactStiffnessEstimator est({.source = StiffnessSource::method});
  run(est, field, 400);  // the secant has learnt the field
  loop::StepResult r = field.at(field.x0);
  Eigen::Matrix3d reported;
  reported << 500, 40, 0, 20, 600, 0, 0, 0, 900;  // asymmetric: symmetrised
  r.tool_stiffness = reported;
  const Eigen::Matrix3d s = est.update(r);
  EXPECT_TRUE(s.isApprox(0.5 * (reported + reported.transpose()), 1e-12));
  // Beyond the device (z renders at most 1480 N/m) it is clamped like the estimate.
  r.tool_stiffness = 5000.0 * Eigen::Matrix3d::Identity();
  EXPECT_TRUE(est.update(r).isApprox(kDevice.asDiagonal().toDenseMatrix(), 1e-9));
  EXPECT_TRUE(within_device(est.stiffness()));
  // A non-finite report never reaches the wire.
  r.tool_stiffness = Eigen::Matrix3d::Constant(std::nan(""));
  EXPECT_TRUE(est.update(r).allFinite());
  // No report: back to the secant, which kept learning meanwhile (~800 N/m along z).
  r.tool_stiffness.reset();
  EXPECT_NEAR(est.update(r)(2, 2), 800.0, 40.0);
}

// StiffnessSource::bounded (the default): the secant is sent, its normal stiffness
// bounded by a reported tangent (the frozen tissue is at least as stiff as the relaxed one).
TEST(ContactStiffness, BoundedSendsTheSecantCappedByTheMethodsTangent) {
  Field field;
  field.s_true = 800.0 * Eigen::Vector3d::UnitZ() * Eigen::Vector3d::UnitZ().transpose();
  ContactStiffnessEstimator est;
  ASSERT_EQ(est.settings().source, StiffnessSource::bounded);
  run(est, field, 400);
  loop::StepResult r = field.at(field.x0);
  r.tool_stiffness = 1400.0 * Eigen::Matrix3d::Identity();  // stiffer: the secant goes out
  EXPECT_NEAR(est.update(r)(2, 2), 800.0, 40.0);
  r.tool_stiffness = 500.0 * Eigen::Matrix3d::Identity();  // softer: caps the normal stiffness
  const Eigen::Vector3d n = r.force.normalized();
  EXPECT_NEAR(n.dot(est.update(r) * n), 500.0, 1e-6);
  EXPECT_TRUE(within_device(est.stiffness()));
  r.tool_stiffness = Eigen::Matrix3d::Constant(std::nan(""));  // never reaches the wire
  EXPECT_TRUE(est.update(r).allFinite());
}

TEST(ContactModelOfAStep, ValidContactCarriesMinusTheStiffness) {
  loop::StepResult r;
  r.contact = true;
  r.tool = {0.025, 0.005, 0.02};
  r.force = {0, 0, 0.8};
  r.penetration = 0.001;
  Eigen::Matrix3d s = Eigen::Matrix3d::Zero();
  s(2, 2) = 700;
  s(0, 0) = 100;
  const ContactModel m = contact_model(r, s, 0.005);
  ASSERT_TRUE(m.valid);
  for (int i = 0; i < 9; ++i)
    EXPECT_EQ(m.stiffness[static_cast<std::size_t>(i)], -s(i / 3, i % 3)) << i;
  EXPECT_DOUBLE_EQ(m.normal[2], 1.0);
  EXPECT_DOUBLE_EQ(m.reference_force[2], 0.8);
  EXPECT_DOUBLE_EQ(m.reference_position[2], 0.02);
  EXPECT_NEAR(m.contact_point[2], 0.02 - 0.004, 1e-15);
}

TEST(ContactModelOfAStep, NoContactOrNoForceIsInvalidWithZeroStiffness) {
  loop::StepResult r;
  r.tool = {0.01, 0.02, 0.03};
  ContactModel m = contact_model(r, Eigen::Matrix3d::Identity(), 0.005);
  EXPECT_FALSE(m.valid);
  for (double k : m.stiffness) EXPECT_EQ(k, 0.0);
  EXPECT_EQ(m.reference_force, (std::array<double, 3>{0, 0, 0}));
  r.contact = true;  // in contact but no force: no direction
  m = contact_model(r, Eigen::Matrix3d::Identity(), 0.005);
  EXPECT_FALSE(m.valid);
}

}  // namespace
}  // namespace hvss::session
