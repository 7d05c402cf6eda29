#include "server/loop/stability_guard.h"

#include "server/tissue/mass_point_model.h"

namespace hvss::loop {

const char* to_string(StepHealth h) {
  switch (h) {
    case StepHealth::kOk:
      return "ok";
    case StepHealth::kSubdivided:
      return "subdivided";
    case StepHealth::kRestored:
      return "restored";
  }
  return "?";
}

void TissueSnapshot::take(const tissue::MassPointModel& model) {
  const auto x = model.positions(), v = model.velocities();
  position_.assign(x.begin(), x.end());
  velocity_.assign(v.begin(), v.end());
}

void TissueSnapshot::restore(tissue::MassPointModel& model, bool at_rest) const {
  for (int i = 0; i < static_cast<int>(position_.size()); ++i) {
    if (model.is_fixed(i)) continue;
    model.move_node(i, position_[i], at_rest ? Eigen::Vector3d::Zero() : velocity_[i]);
  }
}

bool within_limits(const tissue::MassPointModel& model, const StabilityLimits& limits) {
  if (!model.finite()) return false;
  const double v2 = limits.max_node_speed * limits.max_node_speed;
  for (const Eigen::Vector3d& v : model.velocities()) {
    if (v.squaredNorm() > v2) return false;
  }
  return true;
}

}  // namespace hvss::loop
