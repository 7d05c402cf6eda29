#include "server/response/penalty_force.h"

#include "server/deformation/penalty_contact.h"

namespace hvss::response {

Eigen::Vector3d PenaltyForce::tool_force(const deformation::ContactFrame& frame,
                                         const tissue::MassPointModel& model) {
  const auto contact = deformation::penalty_contact(frame, model.positions(), stiffness_);
  stiffness_matrix_.setZero();
  if (frame.in_contact()) {
    deformation::ContactFrame shifted = frame;  // same contacts, the tool moved (header)
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d d = kDifferenceStep * Eigen::Vector3d::Unit(j);
      shifted.tool_centre = frame.tool_centre + d;
      const Eigen::Vector3d fp =
          deformation::penalty_contact(shifted, model.positions(), stiffness_).tool_force;
      shifted.tool_centre = frame.tool_centre - d;
      const Eigen::Vector3d fm =
          deformation::penalty_contact(shifted, model.positions(), stiffness_).tool_force;
      stiffness_matrix_.col(j) = -(fp - fm) / (2 * kDifferenceStep);
    }
  }
  return contact.tool_force;
}

}  // namespace hvss::response
