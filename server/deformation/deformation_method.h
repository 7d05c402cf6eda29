#pragma once
// The deformation step (paper, Sec. II-B): turns this step's contacts into a change of the tissue
// model — forces (penalty), moved points (contact surface) or springs (insert spring).

#include "server/deformation/contact_frame.h"
#include "server/deformation/contact_loads.h"
#include "server/tissue/mass_point_model.h"

#include <string_view>

namespace hvss::deformation {

class DeformationMethod {
 public:
  virtual ~DeformationMethod() = default;
  virtual std::string_view name() const = 0;
  // Called once per server step and tool, before the tissue sub-steps. Loads go into `loads`
  // (summed over the tools, then set on the model by the server step); placements (moved nodes)
  // go to the model directly.
  virtual void apply(const ContactFrame& frame, tissue::MassPointModel& model,
                     ContactLoads& loads) = 0;
  // Called once per server step after the tissue sub-steps, before the collision refit and the
  // force step: lets a placement method (contact surface) undo what the sub-steps pushed back.
  virtual void after_tissue_step(const ContactFrame& /*frame*/, tissue::MassPointModel& /*model*/) {
  }
  // The reaction on the tool of the contact this step applied, after after_tissue_step(): what
  // the tissue pushes back with (action = reaction).
  virtual ContactReaction contact_reaction() const = 0;
};

}  // namespace hvss::deformation
