#include "server/deformation/penalty_contact.h"

#include <algorithm>

namespace hvss::deformation {

double ContactFrame::max_depth() const {
  double d = 0;
  for (const auto& c : contacts) d = std::max(d, c.depth);
  return d;
}

PenaltyContact penalty_contact(const ContactFrame& frame, double stiffness) {
  PenaltyContact out;
  Eigen::Vector3d weighted_normal = Eigen::Vector3d::Zero();
  double depth_sum = 0;
  for (const auto& c : frame.contacts) {
    weighted_normal += c.depth * c.normal;
    depth_sum += c.depth;
  }
  if (depth_sum <= 0 || weighted_normal.squaredNorm() == 0) return out;
  const Eigen::Vector3d normal = weighted_normal.normalized();
  out.tool_force = stiffness * frame.max_depth() * normal;

  // Reaction: each contact takes its depth's share, split over its triangle's nodes by the
  // barycentric weights, so the node forces sum to exactly -tool_force (action = reaction).
  for (const auto& c : frame.contacts) {
    const auto& triangle = (*frame.surfaces)[c.surface].triangles[c.triangle];
    const double share = c.depth / depth_sum;
    for (int k = 0; k < 3; ++k) {
      out.node_forces.emplace_back(triangle[k], -share * c.barycentric[k] * out.tool_force);
    }
  }
  return out;
}

}  // namespace hvss::deformation
