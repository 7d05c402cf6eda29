#pragma once
// The penalty contact model shared by the penalty deformation and the penalty force:
// a penalty force per colliding tissue point from Heidelberger et al. 2004's consistent
// penetration depth and direction (sphere_penetration.h), and the tool force as their exact
// negative sum (action = reaction).
//
//   node i inside the tool:   f_i = k d_i r_i        (d_i, r_i: Heidelberger Sec. 4.2 / 4.3)
//   face contact (coarse):    f   = k e n, split over the triangle's nodes by its barycentric
//                             weights (e: residual face depth, n: from the centre through the
//                             face's closest point)
//   tool:                     F   = -sum of all of the above
//
// k is a per-point stiffness (N/m), as in Heidelberger et al. Sec. 5 and Teschner et al. 2004:
// the total force grows with the number of colliding points, i.e. with the contact area the mesh
// samples. The stiffness of each node force is returned too, so the tissue can take the contact
// implicitly (MassPointModel::set_external_force with stiffness). Heidelberger's depth is used
// because nearest-face normals flip when the closest feature changes.

#include "server/deformation/contact_frame.h"

#include <Eigen/Core>

#include <span>
#include <utility>
#include <vector>

namespace hvss::deformation {

struct PenaltyContact {
  Eigen::Vector3d tool_force{0, 0, 0};                       // on the tool (N)
  std::vector<std::pair<int, Eigen::Vector3d>> node_forces;  // on model nodes, sum = -tool_force
  // -d(force)/d(node position) for each entry of node_forces (same order): k r r^T for a node
  // inside the tool (its depth shrinks by r.dx when it moves by dx); k b n n^T for a face contact's
  // share b, the row-sum lumping of the exact k b b^T n n^T coupling of the triangle's nodes (it
  // bounds that coupling from above, so the implicit treatment stays at least as stable).
  std::vector<Eigen::Matrix3d> node_stiffness;
  double max_depth = 0;  // deepest consistent node depth or exact face depth (m)
};

// Penetration measured at `positions` (the model's global node positions); no force without
// contacts in the frame (the collision stage decides whether the tool touches at all).
PenaltyContact penalty_contact(const ContactFrame& frame,
                               std::span<const Eigen::Vector3d> positions, double stiffness);
// The same at frame.positions; throws std::invalid_argument when the frame has contacts but no
// positions (the model is needed, there is no contacts-only fallback).
PenaltyContact penalty_contact(const ContactFrame& frame, double stiffness);

}  // namespace hvss::deformation
