#include "server/deformation/penalty_contact.h"

#include "server/deformation/sphere_penetration.h"

#include <algorithm>
#include <stdexcept>

namespace hvss::deformation {

double ContactFrame::max_depth() const {
  double d = 0;
  for (const auto& c : contacts) d = std::max(d, c.depth);
  return d;
}

PenaltyContact penalty_contact(const ContactFrame& frame,
                               std::span<const Eigen::Vector3d> positions, double stiffness) {
  PenaltyContact out;
  if (!frame.in_contact()) return out;
  const SpherePenetration pen = sphere_penetration(frame, positions);
  out.node_forces.reserve(pen.nodes.size() + 3 * pen.faces.size());
  out.node_stiffness.reserve(out.node_forces.capacity());
  for (const auto& p : pen.nodes) {
    out.node_forces.emplace_back(p.node, stiffness * p.depth * p.direction);
    out.node_stiffness.push_back(stiffness * p.direction * p.direction.transpose());
    out.max_depth = std::max(out.max_depth, p.depth);
  }
  for (const auto& f : pen.faces) {
    const Eigen::Vector3d force = stiffness * f.depth * f.direction;
    const Eigen::Matrix3d nn = f.direction * f.direction.transpose();
    for (int k = 0; k < 3; ++k) {
      if (f.barycentric[k] != 0) {
        out.node_forces.emplace_back(f.nodes[k], f.barycentric[k] * force);
        out.node_stiffness.push_back(stiffness * f.barycentric[k] * nn);
      }
    }
    out.max_depth = std::max(out.max_depth, f.face_depth);
  }
  // Summed from the very vectors handed to the tissue, so action = reaction holds to rounding of
  // one summation, not of two separately computed totals.
  for (const auto& [node, f] : out.node_forces) out.tool_force -= f;
  return out;
}

PenaltyContact penalty_contact(const ContactFrame& frame, double stiffness) {
  if (frame.in_contact() && frame.positions.empty()) {
    throw std::invalid_argument("penalty_contact: the frame has contacts but no model positions");
  }
  return penalty_contact(frame, frame.positions, stiffness);
}

}  // namespace hvss::deformation
