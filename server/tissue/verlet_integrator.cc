#include "server/tissue/verlet_integrator.h"

#include <algorithm>
#include <cmath>

namespace hvss::tissue {

void VerletIntegrator::step(const ConstraintSet& cs, NodeState& s, const Loads& loads, double dt) {
  const std::size_t n = s.position.size();
  force_.assign(n, Eigen::Vector3d::Zero());
  cs.add_forces(s.position, s.velocity, force_);
  external_loads_at(loads, s.position, external_);
  double max_f2 = 0, max_v2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (s.fixed[i]) {
      s.velocity[i].setZero();
      continue;
    }
    const Eigen::Vector3d f = force_[i] + external_[i] + s.mass[i] * loads.gravity;
    max_f2 = std::max(max_f2, f.squaredNorm());
    s.velocity[i] += dt * (f / s.mass[i]);
    s.position[i] += dt * s.velocity[i];
    max_v2 = std::max(max_v2, s.velocity[i].squaredNorm());
  }
  max_net_force_ = std::sqrt(max_f2);
  max_velocity_ = std::sqrt(max_v2);
}

}  // namespace hvss::tissue
