#pragma once
// The penalty contact model shared by the penalty deformation and the penalty force: a force
// k·d·n on the tool and its exact reaction spread over the touched tissue nodes.
//
// Baseline of issue #2: depth d is the deepest contact, n the depth-weighted mean of the contact
// normals. Heidelberger et al. 2004's consistent depth replaces it in issue #3.

#include "server/deformation/contact_frame.h"

#include <Eigen/Core>

#include <utility>
#include <vector>

namespace hvss::deformation {

struct PenaltyContact {
  Eigen::Vector3d tool_force{0, 0, 0};                       // on the tool (N)
  std::vector<std::pair<int, Eigen::Vector3d>> node_forces;  // on model nodes, sum = -tool_force
};

PenaltyContact penalty_contact(const ContactFrame& frame, double stiffness);

}  // namespace hvss::deformation
