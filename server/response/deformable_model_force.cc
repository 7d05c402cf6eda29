#include "server/response/deformable_model_force.h"

namespace hvss::response {

Eigen::Vector3d DeformableModelForce::tool_force(const deformation::ContactFrame& frame,
                                                 const tissue::MassPointModel& model) {
  if (!frame.in_contact()) return Eigen::Vector3d::Zero();
  const int n = model.node_count();
  internal_.resize(n);
  in_area_.assign(n, 0);
  area_.clear();
  for (const auto& c : frame.contacts) {
    for (const auto node : (*frame.surfaces)[c.surface].triangles[c.triangle]) {
      if (in_area_[node] || model.is_fixed(node)) continue;
      in_area_[node] = 1;
      area_.push_back(static_cast<int>(node));
    }
  }
  model.internal_forces(internal_);
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (int node : area_) f += internal_[node];
  return f;
}

}  // namespace hvss::response
