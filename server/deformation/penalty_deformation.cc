#include "server/deformation/penalty_deformation.h"

#include "server/deformation/penalty_contact.h"

namespace hvss::deformation {

void PenaltyDeformation::apply(const ContactFrame& frame, tissue::MassPointModel& model) {
  model.clear_external_forces();
  if (!frame.in_contact()) return;
  // Nodes shared by several contacts accumulate: sum before setting.
  std::vector<Eigen::Vector3d> forces(model.node_count(), Eigen::Vector3d::Zero());
  std::vector<int> touched;
  for (const auto& [node, f] : penalty_contact(frame, model.positions(), stiffness_).node_forces) {
    if (forces[node].isZero()) touched.push_back(node);
    forces[node] += f;
  }
  for (int node : touched) model.set_external_force(node, forces[node]);
}

}  // namespace hvss::deformation
