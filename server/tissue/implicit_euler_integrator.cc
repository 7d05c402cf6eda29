#include "server/tissue/implicit_euler_integrator.h"

#include <algorithm>
#include <cmath>

namespace hvss::tissue {

CgResult ImplicitEulerIntegrator::step(const ConstraintSet& cs, NodeState& s, const Loads& loads,
                                       double dt) {
  return step(cs, s, loads, dt, cs.everything(s.fixed), 0);
}

CgResult ImplicitEulerIntegrator::step(const ConstraintSet& cs, NodeState& s, const Loads& loads,
                                       double dt, const ActiveSet& active, std::uint64_t generation,
                                       const CgDeadline& deadline) {
  const std::size_t n = s.position.size();
  const auto frozen = active.frozen;
  const IndexList nodes = active.nodes;
  force_.assign(n, Eigen::Vector3d::Zero());
  kv_.assign(n, Eigen::Vector3d::Zero());
  rhs_.assign(n, Eigen::Vector3d::Zero());
  net_force_.resize(n);
  if (dv_.size() != n || !options_.warm_start) {
    dv_.assign(n, Eigen::Vector3d::Zero());
    prev_dv_.assign(n, Eigen::Vector3d::Zero());
    prev2_dv_.assign(n, Eigen::Vector3d::Zero());
    carry_.clear();
  } else if (carry_.size() == n) {
    // The last solve stopped on its deadline (the header): its dv estimate is dv + z, the
    // history's entry; the warm start adds z once more for the next step's answer to the missing
    // velocity (c = 1, the low end of [1, 2]), and does not extrapolate: extrapolating truncated
    // iterates step after step diverged on the kidney scene, order 0 did not (docs/PERFORMANCE.md).
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d estimate = dv_[i] + carry_[i];
      prev2_dv_[i] = prev_dv_[i];
      prev_dv_[i] = estimate;
      dv_[i] = estimate + carry_[i];
    }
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
  carry_.clear();

  // Frozen nodes (fixed, asleep) are Dirichlet nodes: dv = 0, and no stale warm start when
  // they wake.
  for (std::size_t i = 0; i < n; ++i) {
    if (!frozen[i]) continue;
    dv_[i].setZero();
    prev_dv_[i].setZero();
    prev2_dv_[i].setZero();
  }

  const double setup_start = deadline.clock != nullptr ? (*deadline.clock)() : 0;
  // One pass: forces, K v, and A = M + h D + h^2 K (Baraff & Witkin Eq. 6, df/dx = -K).
  system_.linearise(cs, s.position, s.velocity, s.mass, active, {1, dt, dt * dt}, force_, kv_,
                    loads.stiffness);
  external_loads_at(loads, s.position, external_);
  std::size_t free = 0;
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    const auto i = static_cast<std::size_t>(nodes[k]);
    if (frozen[i]) continue;
    ++free;
    const Eigen::Vector3d f = force_[i] + external_[i] + s.mass[i] * loads.gravity;
    net_force_[i] = f;
    rhs_[i] = dt * (f - dt * kv_[i]);
  }

  // Absolute floor: an RMS force of cg_force_floor per free node, as an impulse (solver_options.h).
  const double absolute = dt * options_.cg_force_floor * std::sqrt(static_cast<double>(free));
  const bool two_level =
      options_.preconditioner == ImplicitSolverOptions::Preconditioner::two_level;
  deferred_ = false;
  if (two_level) {
    bool restart = false;
    if (!coarse_) {
      coarse_.emplace(cs, s.position, s.fixed, options_.coarse_nodes_per_aggregate,
                      options_.coarse_rotations);
      masked_generation_ = generation - 1;
      restart = true;
    }
    if (generation != masked_generation_) {
      // A lagged coarse matrix with the new mask is still an SPD preconditioner (coarse_space.h);
      // refresh early only when the awake region changed by more than a fifth.
      coarse_->mask(frozen);
      masked_generation_ = generation;
      const int now = static_cast<int>(free);
      if (5 * std::abs(now - awake_at_refresh_) > std::max(awake_at_refresh_, 1)) restart = true;
    }
    // A refresh is spread over coarse_refresh_parts solves (the first is made at once): a whole
    // one costs 1.3 ms on the kidney and 3-4 ms on the 2x kidney, too much for one step's p99.
    if (restart ||
        (solves_since_refresh_ >= options_.coarse_refresh_steps && !coarse_->refreshing())) {
      coarse_->begin_refresh(s.position);
      refresh_parts_ = coarse_->ready() ? std::max(1, options_.coarse_refresh_parts) : 1;
      refresh_part_ = 0;
      solves_since_refresh_ = 0;
      awake_at_refresh_ = static_cast<int>(free);
    }
    if (coarse_->refreshing()) {
      // Under a deadline a part waits while the time left is less than the last part took (the
      // coarse matrix in use stays valid), for up to 4 refresh periods.
      const bool fits = deadline.clock == nullptr || !coarse_->ready() ||
                        solves_since_refresh_ >= 4 * options_.coarse_refresh_steps ||
                        (*deadline.clock)() + part_cost_ <= deadline.at;
      if (fits) {
        // The parts, then the factor in a solve of its own (it costs about what a part does:
        // 0.3 ms on the kidney, 1 ms on the 2x kidney); a whole refresh does both at once.
        const double start = deadline.clock != nullptr ? (*deadline.clock)() : 0;
        if (refresh_part_ < refresh_parts_) {
          coarse_->refresh_part(system_, refresh_part_++, refresh_parts_);
          if (refresh_parts_ == 1) coarse_->finish_refresh();
        } else {
          coarse_->finish_refresh();
        }
        if (deadline.clock != nullptr) part_cost_ = (*deadline.clock)() - start;
      } else {
        deferred_ = true;
      }
    }
    ++solves_since_refresh_;
  }
  if (deadline.clock != nullptr) setup_cost_ = (*deadline.clock)() - setup_start;
  const bool use_factor =
      options_.preconditioner == ImplicitSolverOptions::Preconditioner::sparse_factor;
  if (use_factor) {
    if (!factor_ || generation != factored_generation_ ||
        solves_since_factor_ >= options_.factor_refresh_steps) {
      if (!factor_) factor_.emplace();
      factor_->refresh(system_);
      factored_generation_ = generation;
      solves_since_factor_ = 0;
    }
    ++solves_since_factor_;
  }
  const bool factored = use_factor && factor_->ready();
  const auto inv_diag = system_.inverse_block_diagonal();
  const CgResult result = solve_pcg(
      [&](std::span<const Eigen::Vector3d> p, std::span<Eigen::Vector3d> y) {
        system_.apply(p, y);
      },
      [&](std::span<const Eigen::Vector3d> r, std::span<Eigen::Vector3d> z) {
        if (factored) return factor_->apply(r, z, frozen);
        for (std::size_t k = 0; k < nodes.size(); ++k) {
          const auto i = static_cast<std::size_t>(nodes[k]);
          z[i] = inv_diag[i] * r[i];
        }
        if (two_level) coarse_->add_correction(r, z);
      },
      rhs_, dv_, options_.cg_tolerance, options_.cg_max_iterations, ws_, absolute, nodes, deadline);
  if (result.out_of_time && options_.warm_start) {
    carry_.assign(n, Eigen::Vector3d::Zero());
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      const auto i = static_cast<std::size_t>(nodes[k]);
      if (!frozen[i]) carry_[i] = ws_.z[i];
    }
  }

  for (std::size_t k = 0; k < nodes.size(); ++k) {
    const auto i = static_cast<std::size_t>(nodes[k]);
    if (frozen[i]) {
      s.velocity[i].setZero();
      continue;
    }
    s.velocity[i] += dv_[i];
    s.position[i] += dt * s.velocity[i];
  }
  return result;
}

}  // namespace hvss::tissue
