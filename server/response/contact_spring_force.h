#pragma once
// The insert-spring response force on the deformed tissue (FORCE_INSERT_SPRING, "insert_spring",
// the default): the force of the zero-length springs through which the deformation step holds the
// tissue against the tool, read at the state the tissue sub-steps reached
// (DeformationMethod::contact_reaction):
//   - contact surface: the springs of its hold, one per touched face, tool end on the contact
//     surface, tissue end the face's material point (contact_surface.h);
//   - insert spring: its inserted springs (inserted_springs.h), tissue ends material points;
//   - penalty: its penalty springs, tool end on the tool's surface (penalty_contact.h).
// These are the loads the tissue is pushed with, so the tool feels exactly what it applies
// (action = reaction), and at rest what the tissue passes to its supports. Why this and not
// springs to the rest positions: docs/ARCHITECTURE.md, "The hybrid's force".

#include "server/response/force_method.h"

namespace hvss::response {

class ContactSpringForce final : public ForceMethod {
 public:
  std::string_view name() const override { return "insert_spring"; }
  Eigen::Vector3d tool_force(const deformation::ContactFrame& frame,
                             const tissue::MassPointModel& /*model*/) override {
    stiffness_ = frame.reaction.stiffness;
    return frame.reaction.force;
  }
  // The deformation's tangent where it has one a device can render (the insert springs);
  // otherwise nullopt, and the server estimates the contact's stiffness from the tool's motion
  // (the contact-surface hold is ~1e5 N/m per face: the tissue's compliance behind it, not the
  // hold, is what the user should feel).
  std::optional<Eigen::Matrix3d> tool_stiffness() const override { return stiffness_; }

 private:
  std::optional<Eigen::Matrix3d> stiffness_;
};

}  // namespace hvss::response
