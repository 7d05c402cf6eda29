#include "server/deformation/penalty_deformation.h"

#include "server/deformation/penalty_contact.h"

namespace hvss::deformation {

void PenaltyDeformation::apply(const ContactFrame& frame, tissue::MassPointModel& model,
                               ContactLoads& loads) {
  applied_.clear();
  if (!frame.in_contact()) return;
  // The contact's stiffness goes with its force, so the tissue takes the penalty spring
  // implicitly (no chatter at stiff k). Nodes shared by several contacts accumulate in `loads`.
  const PenaltyContact contact = penalty_contact(frame, model.positions(), stiffness_);
  for (std::size_t c = 0; c < contact.node_forces.size(); ++c) {
    const auto& [node, f] = contact.node_forces[c];
    loads.add(node, f, contact.node_stiffness[c]);
    applied_.add(node, f, contact.node_stiffness[c], model.positions()[node]);
  }
}

void PenaltyDeformation::after_tissue_step(const ContactFrame& /*frame*/,
                                           tissue::MassPointModel& model) {
  reaction_ = applied_.reaction(model.positions());
}

}  // namespace hvss::deformation
