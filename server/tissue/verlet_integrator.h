#pragma once
// Explicit position Verlet, the integrator of Teschner et al. 2004 (Sec. 4):
//   x(t+h) = 2 x(t) - x(t-h) + h^2 F(t)/m,   v(t+h) = (x(t+h) - x(t)) / h.
// Written in its equivalent velocity form v += h F/m, x += h v (identical for a constant h, and
// still consistent when the caller changes h), so the state is (x, v) as for the implicit
// integrator. The damping force uses v(t), the backward difference, as in Teschner.
// Conditionally stable: see MassPointModel::explicit_step_limit_estimate().

#include <Eigen/Core>

#include <span>
#include <vector>

#include "server/tissue/constraint_set.h"
#include "server/tissue/node_state.h"

namespace hvss::tissue {

class VerletIntegrator {
 public:
  void step(const ConstraintSet& cs, NodeState& s, const Loads& loads, double dt);
  // The nodes of `active` only, its frozen nodes held still (region sleeping, active_region.h).
  void step(const ConstraintSet& cs, NodeState& s, const Loads& loads, double dt,
            const ActiveSet& active);
  // Of the last step, per integrated node: the net force at its start [N] (the sleeping test).
  std::span<const Eigen::Vector3d> net_force() const { return net_force_; }

 private:
  // scratch, kept to avoid allocation per step
  std::vector<Eigen::Vector3d> force_, external_, net_force_;
};

}  // namespace hvss::tissue
