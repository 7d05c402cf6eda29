#pragma once
// Linearised backward Euler (Baraff & Witkin 1998, "Large steps in cloth simulation", Eq. 6-7):
// one Newton step of  v1 = v0 + h M^-1 f(x0 + h v1, v1),  i.e.
//   (M + h D + h^2 K) dv = h (f0 - h K v0),   v1 = v0 + dv,   x1 = x0 + h v1,
// with K = -df/dx (PSD Gauss-Newton, linearised_system.h) and D = -df/dv. Solved by block-Jacobi
// preconditioned CG, matrix-free on gradients cached once per step, warm-started from the
// previous step's dv. Unconditionally stable for the linearised system; the truncated CG
// iterate keeps that in practice because CG's first iterations remove the stiff (high-frequency)
// error components first.

#include <Eigen/Core>

#include <optional>
#include <vector>

#include "server/tissue/coarse_space.h"

#include "server/tissue/constraint_set.h"
#include "server/tissue/linearised_system.h"
#include "server/tissue/node_state.h"
#include "server/tissue/pcg.h"
#include "server/tissue/solver_options.h"

namespace hvss::tissue {

class ImplicitEulerIntegrator {
 public:
  explicit ImplicitEulerIntegrator(ImplicitSolverOptions options = {}) : options_(options) {}
  void set_options(const ImplicitSolverOptions& o) {
    options_ = o;
    coarse_.reset();
  }
  const ImplicitSolverOptions& options() const { return options_; }

  CgResult step(const ConstraintSet& cs, NodeState& s, const Loads& loads, double dt);
  // Of the last step, over free nodes: the largest net force (internal + external + gravity) at
  // its start [N] and the largest velocity at its end [m/s] (the sleeping test).
  double max_net_force() const { return max_net_force_; }
  double max_velocity() const { return max_velocity_; }
  // Forget the warm start (after the model was put at rest by sleeping).
  void reset_warm_start() { dv_.clear(); }
  // The coarse level of the two-level preconditioner, if one was built (for tests and benches).
  const CoarseSpace* coarse_space() const { return coarse_ ? &*coarse_ : nullptr; }

 private:
  double max_net_force_ = 0, max_velocity_ = 0;
  ImplicitSolverOptions options_;
  LinearisedSystem system_;
  std::vector<Eigen::Vector3d> force_, external_, rhs_, kv_, dv_, prev_dv_, prev2_dv_;
  CgWorkspace ws_;
  std::optional<CoarseSpace> coarse_;
  int solves_since_refresh_ = 0;
};

}  // namespace hvss::tissue
