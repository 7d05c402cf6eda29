#include "server/session/feedback_model.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>

namespace hvss::session {
namespace {

std::array<double, 3> arr(const Eigen::Vector3d& x) { return {x.x(), x.y(), x.z()}; }

bool valid_contact(const loop::StepResult& step) {
  return step.contact && step.force.allFinite() && step.force.norm() > kMinContactForceN;
}

}  // namespace

Eigen::Matrix3d project_to_device(const Eigen::Matrix3d& s,
                                  const Eigen::Vector3d& device_max_n_per_m) {
  const Eigen::Vector3d root = device_max_n_per_m.cwiseSqrt();
  const Eigen::Vector3d inv_root = root.cwiseInverse();
  // Whitened by the device limits, where "within the limits" is simply eigenvalues in [0, 1].
  const Eigen::Matrix3d sym = 0.5 * (s + s.transpose());
  const Eigen::Matrix3d m = inv_root.asDiagonal() * sym * inv_root.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m);
  const Eigen::Vector3d clamped = eig.eigenvalues().cwiseMax(0.0).cwiseMin(1.0);
  const Eigen::Matrix3d mc =
      eig.eigenvectors() * clamped.asDiagonal() * eig.eigenvectors().transpose();
  Eigen::Matrix3d out = root.asDiagonal() * mc * root.asDiagonal();
  return 0.5 * (out + out.transpose());  // exactly symmetric despite rounding
}

ContactStiffnessEstimator::ContactStiffnessEstimator(ContactStiffnessSettings settings)
    : settings_(settings) {}

void ContactStiffnessEstimator::reset() {
  have_previous_ = false;
  a_.setZero();
  b_.setZero();
  s_.setZero();
}

const Eigen::Matrix3d& ContactStiffnessEstimator::update(const loop::StepResult& step) {
  if (!valid_contact(step) || !step.tool.allFinite()) {
    reset();
    return s_;
  }
  if (have_previous_) {
    const Eigen::Vector3d dx = step.tool - x_prev_;
    const Eigen::Vector3d df = step.force - f_prev_;
    const double keep = std::exp(-dx.norm() / settings_.memory_m);
    a_ = keep * a_ + df * dx.transpose();
    b_ = keep * b_ + dx * dx.transpose();
  }
  x_prev_ = step.tool;
  f_prev_ = step.force;
  have_previous_ = true;

  if (step.tool_stiffness && settings_.source == StiffnessSource::method) {
    // The force method's own tangent (ForceMethod::tool_stiffness): used as it is, symmetrised
    // and projected like the estimate; the secant above keeps learning for when it is absent.
    s_ = project_to_device(*step.tool_stiffness, settings_.device_max_n_per_m);
    if (!s_.allFinite()) s_.setZero();
    return s_;
  }
  const Eigen::Vector3d n = step.force.normalized();
  const double lambda = settings_.prior_weight_m * settings_.prior_weight_m;
  const Eigen::Matrix3d k0 = -settings_.prior_n_per_m * n * n.transpose();
  // B + lambda I is symmetric positive definite (lambda > 0): the inverse always exists.
  const Eigen::Matrix3d k =
      (a_ + lambda * k0) * (b_ + lambda * Eigen::Matrix3d::Identity()).inverse();
  s_ = project_to_device(-k, settings_.device_max_n_per_m);
  if (step.tool_stiffness && settings_.source == StiffnessSource::bounded) {
    // The frozen tangent bounds the relaxed slope along the normal, where the force acts; a
    // uniform scale keeps the secant's directions (there is no unique PSD-order minimum).
    const Eigen::Matrix3d t = project_to_device(*step.tool_stiffness, settings_.device_max_n_per_m);
    const double sn = n.dot(s_ * n), tn = n.dot(t * n);
    if (sn > tn && sn > 0) s_ *= std::max(0.0, tn) / sn;
  }
  if (!s_.allFinite()) s_.setZero();  // never send a non-finite model
  return s_;
}

ContactModel contact_model(const loop::StepResult& step, const Eigen::Matrix3d& stiffness,
                           double tool_radius_m) {
  ContactModel out;
  out.valid = valid_contact(step) && stiffness.allFinite();
  out.reference_position = arr(step.tool);
  if (!out.valid) {
    out.contact_point = arr(step.tool);
    return out;  // zero normal, stiffness and force
  }
  out.reference_force = arr(step.force);
  const Eigen::Vector3d n = step.force.normalized();
  out.normal = arr(n);
  out.contact_point = arr(step.tool - n * (tool_radius_m - step.penetration));
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      out.stiffness[static_cast<std::size_t>(3 * r + c)] = -stiffness(r, c);
  }
  return out;
}

}  // namespace hvss::session
