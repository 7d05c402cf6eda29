#include "server/tissue/system_operator.h"

#include <Eigen/LU>

namespace hvss::tissue {
namespace {

template <class Constraint, std::size_t N = Constraint::kNodes>
void apply_family(std::span<const Constraint> cs, const std::array<Eigen::Vector3d, N>* grad,
                  SystemCoefficients coef, std::span<const Eigen::Vector3d> p,
                  std::span<Eigen::Vector3d> y) {
  for (std::size_t c = 0; c < cs.size(); ++c) {
    const Constraint& k = cs[c];
    const auto& g = grad[c];
    double s = 0;
    for (std::size_t a = 0; a < N; ++a) s += g[a].dot(p[k.nodes[a]]);
    s *= coef.damping * k.damping + coef.stiffness * k.stiffness;
    for (std::size_t a = 0; a < N; ++a) y[k.nodes[a]] += s * g[a];
  }
}

template <class Constraint, std::size_t N = Constraint::kNodes>
void diagonal_family(std::span<const Constraint> cs, const std::array<Eigen::Vector3d, N>* grad,
                     SystemCoefficients coef, std::span<Eigen::Matrix3d> d) {
  for (std::size_t c = 0; c < cs.size(); ++c) {
    const Constraint& k = cs[c];
    const double s = coef.damping * k.damping + coef.stiffness * k.stiffness;
    for (std::size_t a = 0; a < N; ++a) d[k.nodes[a]] += s * grad[c][a] * grad[c][a].transpose();
  }
}

}  // namespace

void apply_system(const ConstraintSet& cs, const Linearisation& lin, std::span<const double> mass,
                  std::span<const std::uint8_t> fixed, SystemCoefficients coef,
                  std::span<const Eigen::Vector3d> p, std::span<Eigen::Vector3d> y) {
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = (coef.mass * mass[i]) * p[i];

  for (std::size_t c = 0; c < cs.distance.size(); ++c) {
    const DistanceConstraint& k = cs.distance[c];
    const Eigen::Vector3d& g = lin.distance_grad[c];
    const Eigen::Vector3d dp = p[k.nodes[1]] - p[k.nodes[0]];
    const double gdp = g.dot(dp);
    Eigen::Vector3d out = ((coef.damping * k.damping + coef.stiffness * k.stiffness) * gdp) * g;
    const double curvature = coef.stiffness * lin.distance_curvature[c];
    if (curvature != 0) {
      // g (I - n n^T) dp with n = g / |g| = g L0.
      out += curvature * (dp - (gdp * k.rest * k.rest) * g);
    }
    y[k.nodes[1]] += out;
    y[k.nodes[0]] -= out;
  }
  apply_family<AreaConstraint>(cs.area, lin.area_grad.data(), coef, p, y);
  apply_family<VolumeConstraint>(cs.volume, lin.volume_grad.data(), coef, p, y);
  for (const BindingSpring& b : cs.bindings) {
    const Eigen::Vector3d out =
        (coef.damping * b.damping + coef.stiffness * b.stiffness) * b.offset(p);
    y[b.node] += out;
    for (int a = 0; a < 4; ++a) y[b.tet[a]] -= b.weights[a] * out;
  }
  for (std::size_t i = 0; i < y.size(); ++i) {
    if (fixed[i]) y[i].setZero();
  }
}

void system_block_diagonal_inverse(const ConstraintSet& cs, const Linearisation& lin,
                                   std::span<const double> mass,
                                   std::span<const std::uint8_t> fixed, SystemCoefficients coef,
                                   std::span<Eigen::Matrix3d> inv) {
  for (std::size_t i = 0; i < inv.size(); ++i) {
    inv[i] = (coef.mass * mass[i]) * Eigen::Matrix3d::Identity();
  }
  for (std::size_t c = 0; c < cs.distance.size(); ++c) {
    const DistanceConstraint& k = cs.distance[c];
    const Eigen::Vector3d& g = lin.distance_grad[c];
    const double s = coef.damping * k.damping + coef.stiffness * k.stiffness;
    const double curvature = coef.stiffness * lin.distance_curvature[c];
    Eigen::Matrix3d block = s * g * g.transpose();
    if (curvature != 0) {
      block += curvature * (Eigen::Matrix3d::Identity() - (k.rest * k.rest) * g * g.transpose());
    }
    inv[k.nodes[0]] += block;
    inv[k.nodes[1]] += block;
  }
  diagonal_family<AreaConstraint>(cs.area, lin.area_grad.data(), coef, inv);
  diagonal_family<VolumeConstraint>(cs.volume, lin.volume_grad.data(), coef, inv);
  for (const BindingSpring& b : cs.bindings) {
    const double s = coef.damping * b.damping + coef.stiffness * b.stiffness;
    inv[b.node] += s * Eigen::Matrix3d::Identity();
    for (int a = 0; a < 4; ++a) {
      inv[b.tet[a]] += (s * b.weights[a] * b.weights[a]) * Eigen::Matrix3d::Identity();
    }
  }
  for (std::size_t i = 0; i < inv.size(); ++i) {
    if (fixed[i]) {
      inv[i].setZero();
    } else {
      // Positive definite whenever the node has mass; a massless free node would be singular.
      inv[i] = inv[i].inverse().eval();
    }
  }
}

}  // namespace hvss::tissue
