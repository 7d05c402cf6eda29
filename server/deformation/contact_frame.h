#pragma once
// What one server step knows of one tool's contact: from the preprocessing, where the tool is,
// where it first touched (Algorithm I) and the contacts found there; from the deformation step,
// the contact's reaction, which the force-feedback step reads.

#include "server/collision/collision_world.h"
#include "server/scene/surface_table.h"

#include <Eigen/Core>

#include <optional>
#include <span>
#include <vector>

namespace hvss::deformation {

// The reaction on the tool of the contact a deformation method made this step: minus the load
// its springs, hold or penalty loads put on the tissue, at the state the tissue sub-steps reached
// (DeformationMethod::contact_reaction).
struct ContactReaction {
  Eigen::Vector3d force{0, 0, 0};  // on the tool (N)
  // -dF/dx of that force in the tool centre with the tissue held fixed (N/m), where the method
  // has a tangent a haptic device can render; nullopt otherwise (the server then estimates one).
  std::optional<Eigen::Matrix3d> stiffness;
};

struct ContactFrame {
  Eigen::Vector3d tool_centre{0, 0, 0};
  double tool_radius = 0;
  // First-contact position of the tool centre on its last motion (Algorithm I), when this step's
  // motion went from free to colliding.
  std::optional<Eigen::Vector3d> first_contact;
  std::vector<collision::Contact> contacts;
  const scene::SurfaceTable* surfaces = nullptr;  // maps contacts to model nodes
  // The model's global node positions the contact models measure penetration at; empty unless
  // the caller sets it (penalty_contact(frame, stiffness) needs it; the deformation and force
  // steps pass model.positions() to penalty_contact explicitly instead).
  std::span<const Eigen::Vector3d> positions{};
  // The server step this frame is for (s); 0 when unknown (the contact surface then predicts no
  // motion within the step).
  double step_s = 0;
  // Set by the server step after the deformation step, for the force step.
  ContactReaction reaction{};

  bool in_contact() const { return !contacts.empty(); }
  double max_depth() const;
};

}  // namespace hvss::deformation
