#include "server/response/deformable_model_force.h"

#include "server/deformation/sphere_penetration.h"

#include <numeric>

namespace hvss::response {

Eigen::Vector3d DeformableModelForce::tool_force(const deformation::ContactFrame& frame,
                                                 const tissue::MassPointModel& model) {
  if (frame.surfaces == nullptr) return Eigen::Vector3d::Zero();
  const int n = model.node_count();
  in_area_.assign(n, 0);
  area_.clear();
  const auto add = [&](auto nodes) {
    for (const auto node : nodes) {
      if (in_area_[node] || model.is_fixed(static_cast<int>(node))) continue;
      in_area_[node] = 1;
      area_.push_back(static_cast<int>(node));
    }
  };
  for (const auto& c : frame.contacts) add((*frame.surfaces)[c.surface].triangles[c.triangle]);
  // Every surface the tool can touch (the scene's tool.touches).
  for (const auto& face : deformation::overlapping_faces(
           *frame.surfaces, scene::tool_surfaces(*frame.surfaces), model.positions(),
           frame.tool_centre, frame.tool_radius + kAreaBand)) {
    add(face.nodes);
  }
  if (area_.empty()) return Eigen::Vector3d::Zero();
  internal_.resize(n);
  model.internal_forces(internal_);
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (int node : area_) f += internal_[node];
  return f;
}

}  // namespace hvss::response
