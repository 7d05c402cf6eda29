#pragma once
// What the preprocessing step hands to the deformation and force-feedback steps for one server
// step: where the tool is, where it first touched (Algorithm I), and the contacts found there.

#include "server/collision/collision_world.h"
#include "server/scene/surface_table.h"

#include <Eigen/Core>

#include <optional>
#include <span>
#include <vector>

namespace hvss::deformation {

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

  bool in_contact() const { return !contacts.empty(); }
  double max_depth() const;
};

}  // namespace hvss::deformation
