#include "server/tissue/verlet_integrator.h"

namespace hvss::tissue {

void VerletIntegrator::step(const ConstraintSet& cs, NodeState& s, const Loads& loads, double dt) {
  const std::size_t n = s.position.size();
  force_.assign(n, Eigen::Vector3d::Zero());
  cs.add_forces(s.position, s.velocity, force_);
  for (std::size_t i = 0; i < n; ++i) {
    if (s.fixed[i]) {
      s.velocity[i].setZero();
      continue;
    }
    const Eigen::Vector3d a = (force_[i] + loads.external[i]) / s.mass[i] + loads.gravity;
    s.velocity[i] += dt * a;
    s.position[i] += dt * s.velocity[i];
  }
}

}  // namespace hvss::tissue
