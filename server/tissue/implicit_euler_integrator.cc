#include "server/tissue/implicit_euler_integrator.h"

#include "server/tissue/system_operator.h"

namespace hvss::tissue {

CgResult ImplicitEulerIntegrator::step(const ConstraintSet& cs, NodeState& s, const Loads& loads,
                                       double dt) {
  const std::size_t n = s.position.size();
  force_.assign(n, Eigen::Vector3d::Zero());
  rhs_.resize(n);
  kv_.resize(n);
  inv_diag_.resize(n);
  if (dv_.size() != n || !options_.warm_start) dv_.assign(n, Eigen::Vector3d::Zero());

  cs.add_forces(s.position, s.velocity, force_, &lin_);

  // Right-hand side h (f - h K v) (Baraff & Witkin Eq. 6 with df/dx = -K).
  apply_system(cs, lin_, s.mass, s.fixed, {0, 0, 1}, s.velocity, kv_);
  for (std::size_t i = 0; i < n; ++i) {
    if (s.fixed[i]) {
      rhs_[i].setZero();
      dv_[i].setZero();
      continue;
    }
    const Eigen::Vector3d f = force_[i] + loads.external[i] + s.mass[i] * loads.gravity;
    rhs_[i] = dt * (f - dt * kv_[i]);
  }

  const SystemCoefficients coef{1, dt, dt * dt};
  system_block_diagonal_inverse(cs, lin_, s.mass, s.fixed, coef, inv_diag_);
  const CgResult result = solve_pcg(
      [&](std::span<const Eigen::Vector3d> p, std::span<Eigen::Vector3d> y) {
        apply_system(cs, lin_, s.mass, s.fixed, coef, p, y);
      },
      inv_diag_, rhs_, dv_, options_.cg_tolerance, options_.cg_max_iterations, ws_);

  for (std::size_t i = 0; i < n; ++i) {
    if (s.fixed[i]) {
      s.velocity[i].setZero();
      continue;
    }
    s.velocity[i] += dv_[i];
    s.position[i] += dt * s.velocity[i];
  }
  return result;
}

}  // namespace hvss::tissue
