#include "server/tissue/implicit_euler_integrator.h"

#include <algorithm>
#include <cmath>

namespace hvss::tissue {

CgResult ImplicitEulerIntegrator::step(const ConstraintSet& cs, NodeState& s, const Loads& loads,
                                       double dt) {
  const std::size_t n = s.position.size();
  force_.assign(n, Eigen::Vector3d::Zero());
  kv_.assign(n, Eigen::Vector3d::Zero());
  rhs_.resize(n);
  if (dv_.size() != n || !options_.warm_start) {
    dv_.assign(n, Eigen::Vector3d::Zero());
    prev_dv_.assign(n, Eigen::Vector3d::Zero());
    prev2_dv_.assign(n, Eigen::Vector3d::Zero());
  } else if (options_.warm_start_order == 1) {
    // dv = h a: linear extrapolation of the acceleration, 2 dv_{n-1} - dv_{n-2}.
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d last = dv_[i];
      dv_[i] = 2 * last - prev_dv_[i];
      prev_dv_[i] = last;
    }
  } else if (options_.warm_start_order == 2) {
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d last = dv_[i];
      dv_[i] = 3 * last - 3 * prev_dv_[i] + prev2_dv_[i];
      prev2_dv_[i] = prev_dv_[i];
      prev_dv_[i] = last;
    }
  }

  // One pass: forces, K v, and A = M + h D + h^2 K (Baraff & Witkin Eq. 6, df/dx = -K).
  system_.linearise(cs, s.position, s.velocity, s.mass, s.fixed, {1, dt, dt * dt}, force_, kv_,
                    loads.stiffness);
  external_loads_at(loads, s.position, external_);
  std::size_t free = 0;
  double max_f2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (s.fixed[i]) {
      rhs_[i].setZero();
      dv_[i].setZero();
      continue;
    }
    ++free;
    const Eigen::Vector3d f = force_[i] + external_[i] + s.mass[i] * loads.gravity;
    max_f2 = std::max(max_f2, f.squaredNorm());
    rhs_[i] = dt * (f - dt * kv_[i]);
  }
  max_net_force_ = std::sqrt(max_f2);

  // Absolute floor: an RMS force of cg_force_floor per free node, as an impulse (solver_options.h).
  const double absolute = dt * options_.cg_force_floor * std::sqrt(static_cast<double>(free));
  const bool two_level =
      options_.preconditioner == ImplicitSolverOptions::Preconditioner::two_level;
  if (two_level) {
    if (!coarse_) {
      coarse_.emplace(s.position, s.fixed, options_.coarse_nodes_per_aggregate,
                      options_.coarse_rotations);
      solves_since_refresh_ = options_.coarse_refresh_steps;
    }
    if (solves_since_refresh_ >= options_.coarse_refresh_steps) {
      coarse_->refresh(system_, s.position);
      solves_since_refresh_ = 0;
    }
    ++solves_since_refresh_;
  }
  const auto inv_diag = system_.inverse_block_diagonal();
  const CgResult result =
      solve_pcg([&](std::span<const Eigen::Vector3d> p,
                    std::span<Eigen::Vector3d> y) { system_.apply(p, y); },
                [&](std::span<const Eigen::Vector3d> r, std::span<Eigen::Vector3d> z) {
                  for (std::size_t i = 0; i < n; ++i) z[i] = inv_diag[i] * r[i];
                  if (two_level) coarse_->add_correction(r, z);
                },
                rhs_, dv_, options_.cg_tolerance, options_.cg_max_iterations, ws_, absolute);

  double max_v2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (s.fixed[i]) {
      s.velocity[i].setZero();
      continue;
    }
    s.velocity[i] += dv_[i];
    s.position[i] += dt * s.velocity[i];
    max_v2 = std::max(max_v2, s.velocity[i].squaredNorm());
  }
  max_velocity_ = std::sqrt(max_v2);
  return result;
}

}  // namespace hvss::tissue
