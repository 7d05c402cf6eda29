#include "server/tissue/verlet_integrator.h"

namespace hvss::tissue {

void VerletIntegrator::step(const ConstraintSet& cs, NodeState& s, const Loads& loads, double dt) {
  step(cs, s, loads, dt, cs.everything(s.fixed));
}

void VerletIntegrator::step(const ConstraintSet& cs, NodeState& s, const Loads& loads, double dt,
                            const ActiveSet& active) {
  const std::size_t n = s.position.size();
  force_.assign(n, Eigen::Vector3d::Zero());
  net_force_.resize(n);
  cs.add_forces(s.position, s.velocity, force_, active);
  external_loads_at(loads, s.position, external_);
  for (std::size_t k = 0; k < active.nodes.size(); ++k) {
    const auto i = static_cast<std::size_t>(active.nodes[k]);
    if (active.frozen[i]) {
      s.velocity[i].setZero();
      continue;
    }
    const Eigen::Vector3d f = force_[i] + external_[i] + s.mass[i] * loads.gravity;
    net_force_[i] = f;
    s.velocity[i] += dt * (f / s.mass[i]);
    s.position[i] += dt * s.velocity[i];
  }
}

}  // namespace hvss::tissue
