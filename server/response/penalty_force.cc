#include "server/response/penalty_force.h"

#include "server/deformation/penalty_contact.h"

namespace hvss::response {

Eigen::Vector3d PenaltyForce::tool_force(const deformation::ContactFrame& frame,
                                         const tissue::MassPointModel& model) {
  return deformation::penalty_contact(frame, model.positions(), stiffness_).tool_force;
}

}  // namespace hvss::response
