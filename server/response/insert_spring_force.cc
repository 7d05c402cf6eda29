#include "server/response/insert_spring_force.h"

namespace hvss::response {

Eigen::Vector3d InsertSpringForce::tool_force(const deformation::ContactFrame& frame,
                                              const tissue::MassPointModel& model) {
  const std::span<const Eigen::Vector3d> state =
      step_start_.empty() ? model.rest_positions() : std::span<const Eigen::Vector3d>(step_start_);
  springs_.update(frame, state, model.rest_positions());
  const Eigen::Vector3d f = springs_.tool_force(frame.tool_centre, state);
  stiffness_ = springs_.tool_stiffness(frame.tool_centre, frame.tool_radius, state);
  const auto now = model.positions();
  step_start_.assign(now.begin(), now.end());
  return f;
}

}  // namespace hvss::response
