#pragma once
// Linearised backward Euler (Baraff & Witkin 1998, "Large steps in cloth simulation", Eq. 6-7):
// one Newton step of  v1 = v0 + h M^-1 f(x0 + h v1, v1),  i.e.
//   (M + h D + h^2 K) dv = h (f0 - h K v0),   v1 = v0 + dv,   x1 = x0 + h v1,
// with K = -df/dx (PSD Gauss-Newton, linearised_system.h) and D = -df/dv. Solved by block-Jacobi
// preconditioned CG, matrix-free on gradients cached once per step, warm-started from the
// previous step's dv. Unconditionally stable for the linearised system; the truncated CG
// iterate keeps that in practice because CG's first iterations remove the stiff (high-frequency)
// error components first.
//
// A solve stopped by its deadline (CgDeadline, ImplicitSolverOptions::step_budget) leaves
// dv = dv* - e. The next step sees the missing velocity in its forces and its h K v term: with
// f = -K x - D v, its right-hand side grows by (h D + 2 h^2 K) e, so its solution is
// ~ dv*_{n+1} + c e, c = A^-1 (h D + 2 h^2 K) in [1, 2]. Extrapolating the truncated dv alone
// would start it ~3e away. The integrator keeps z = B^-1 r of the residual left (an estimate
// of e, free: PCG's last preconditioned residual) and starts the next solve from dv + 2 z (order
// 0, c = 1), with dv + z as that step's entry in the extrapolation history.

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "server/tissue/coarse_space.h"

#include "server/tissue/constraint_set.h"
#include "server/tissue/linearised_system.h"
#include "server/tissue/node_state.h"
#include "server/tissue/pcg.h"
#include "server/tissue/solver_options.h"
#include "server/tissue/sparse_factor.h"

namespace hvss::tissue {

class ImplicitEulerIntegrator {
 public:
  explicit ImplicitEulerIntegrator(ImplicitSolverOptions options = {}) : options_(options) {}
  void set_options(const ImplicitSolverOptions& o) {
    options_ = o;
    coarse_.reset();
    factor_.reset();
  }
  const ImplicitSolverOptions& options() const { return options_; }

  CgResult step(const ConstraintSet& cs, NodeState& s, const Loads& loads, double dt);
  // One step of the nodes of `active` (region sleeping, active_region.h): its frozen nodes are
  // Dirichlet nodes, held still. `generation` changes whenever the active set does (the coarse
  // space's mask follows it).
  // `deadline` (optional) stops the solve early (the carry above).
  CgResult step(const ConstraintSet& cs, NodeState& s, const Loads& loads, double dt,
                const ActiveSet& active, std::uint64_t generation, const CgDeadline& deadline = {});
  // Of the last step, per node: the net force (internal + external + gravity) at its start [N]
  // on the nodes it integrated (the sleeping test).
  std::span<const Eigen::Vector3d> net_force() const { return net_force_; }
  // Forget the warm start (after the model was put at rest by sleeping).
  void reset_warm_start() {
    dv_.clear();
    carry_.clear();
  }
  // Keep the warm start, and go back to it to redo a step (region sleeping's retry).
  void save_warm_start() { saved_ = {dv_, prev_dv_, prev2_dv_, carry_}; }
  void restore_warm_start() {
    dv_ = saved_[0];
    prev_dv_ = saved_[1];
    prev2_dv_ = saved_[2];
    carry_ = saved_[3];
  }
  // Whether the last step put off part of a coarse refresh because its deadline was near.
  bool deferred_work() const { return deferred_; }
  // Under a deadline: what the last step took before its solve (linearisation, coarse refresh
  // part), on the deadline's clock; what a retry of it needs at least.
  double setup_cost() const { return setup_cost_; }
  // The coarse level of the two-level preconditioner, if one was built (for tests and benches).
  const CoarseSpace* coarse_space() const { return coarse_ ? &*coarse_ : nullptr; }

 private:
  ImplicitSolverOptions options_;
  LinearisedSystem system_;
  std::vector<Eigen::Vector3d> force_, external_, rhs_, kv_, dv_, prev_dv_, prev2_dv_, net_force_;
  // B^-1 r left by a solve its deadline stopped (empty after a converged one).
  std::vector<Eigen::Vector3d> carry_;
  std::array<std::vector<Eigen::Vector3d>, 4> saved_;
  CgWorkspace ws_;
  std::optional<CoarseSpace> coarse_;
  std::optional<SparseFactor> factor_;
  std::uint64_t factored_generation_ = 0;  // of the active set the factor was made for
  int solves_since_factor_ = 0;
  int solves_since_refresh_ = 0;
  std::uint64_t masked_generation_ = 0;  // of the active set the coarse mask was made for
  int awake_at_refresh_ = 0;
  int refresh_part_ = 0, refresh_parts_ = 1;  // of the coarse refresh under way
  double part_cost_ = 0;  // of the last part of a coarse refresh, on the deadline's clock
  bool deferred_ = false;
  double setup_cost_ = 0;
};

}  // namespace hvss::tissue
