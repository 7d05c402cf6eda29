#pragma once
// Explicit position Verlet, the integrator of Teschner et al. 2004 (Sec. 4):
//   x(t+h) = 2 x(t) - x(t-h) + h^2 F(t)/m,   v(t+h) = (x(t+h) - x(t)) / h.
// Written in its equivalent velocity form v += h F/m, x += h v (identical for a constant h, and
// still consistent when the caller changes h), so the state is (x, v) as for the implicit
// integrator. The damping force uses v(t), the backward difference, as in Teschner.
// Conditionally stable: see MassPointModel::explicit_step_limit_estimate().

#include <Eigen/Core>

#include <vector>

#include "server/tissue/constraint_set.h"
#include "server/tissue/node_state.h"

namespace hvss::tissue {

class VerletIntegrator {
 public:
  void step(const ConstraintSet& cs, NodeState& s, const Loads& loads, double dt);
  // Of the last step, over free nodes: largest net force at its start, velocity at its end.
  double max_net_force() const { return max_net_force_; }
  double max_velocity() const { return max_velocity_; }

 private:
  double max_net_force_ = 0, max_velocity_ = 0;
  std::vector<Eigen::Vector3d> force_, external_;  // scratch, kept to avoid allocation per step
};

}  // namespace hvss::tissue
