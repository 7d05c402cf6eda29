#include "server/deformation/penalty_deformation.h"

#include "server/deformation/penalty_contact.h"

namespace hvss::deformation {

void PenaltyDeformation::apply(const ContactFrame& frame, tissue::MassPointModel& model) {
  model.clear_external_forces();
  if (!frame.in_contact()) return;
  // Nodes shared by several contacts accumulate: sum before setting. The contact's stiffness goes
  // with its force, so the tissue takes the penalty spring implicitly (no chatter at stiff k).
  const PenaltyContact contact = penalty_contact(frame, model.positions(), stiffness_);
  std::vector<Eigen::Vector3d> forces(model.node_count(), Eigen::Vector3d::Zero());
  std::vector<Eigen::Matrix3d> stiffness(model.node_count(), Eigen::Matrix3d::Zero());
  std::vector<bool> seen(model.node_count(), false);
  std::vector<int> touched;
  for (std::size_t c = 0; c < contact.node_forces.size(); ++c) {
    const auto& [node, f] = contact.node_forces[c];
    if (!seen[node]) {
      seen[node] = true;
      touched.push_back(node);
    }
    forces[node] += f;
    stiffness[node] += contact.node_stiffness[c];
  }
  for (int node : touched) model.set_external_force(node, forces[node], stiffness[node]);
}

}  // namespace hvss::deformation
