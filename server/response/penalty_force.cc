#include "server/response/penalty_force.h"

#include "server/deformation/penalty_contact.h"

namespace hvss::response {

Eigen::Vector3d PenaltyForce::tool_force(const deformation::ContactFrame& frame,
                                         const tissue::MassPointModel&) {
  return deformation::penalty_contact(frame, stiffness_).tool_force;
}

}  // namespace hvss::response
