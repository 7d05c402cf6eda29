#include "server/tissue/implicit_euler_integrator.h"

namespace hvss::tissue {

CgResult ImplicitEulerIntegrator::step(const ConstraintSet& cs, NodeState& s, const Loads& loads,
                                       double dt) {
  const std::size_t n = s.position.size();
  force_.assign(n, Eigen::Vector3d::Zero());
  kv_.assign(n, Eigen::Vector3d::Zero());
  rhs_.resize(n);
  if (dv_.size() != n || !options_.warm_start) dv_.assign(n, Eigen::Vector3d::Zero());

  // One pass: forces, K v, and A = M + h D + h^2 K (Baraff & Witkin Eq. 6, df/dx = -K).
  system_.linearise(cs, s.position, s.velocity, s.mass, s.fixed, {1, dt, dt * dt}, force_, kv_);
  for (std::size_t i = 0; i < n; ++i) {
    if (s.fixed[i]) {
      rhs_[i].setZero();
      dv_[i].setZero();
      continue;
    }
    const Eigen::Vector3d f = force_[i] + loads.external[i] + s.mass[i] * loads.gravity;
    rhs_[i] = dt * (f - dt * kv_[i]);
  }

  const CgResult result = solve_pcg([&](std::span<const Eigen::Vector3d> p,
                                        std::span<Eigen::Vector3d> y) { system_.apply(p, y); },
                                    system_.inverse_block_diagonal(), rhs_, dv_,
                                    options_.cg_tolerance, options_.cg_max_iterations, ws_);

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
