#pragma once
// The local contact model the server sends with each Feedback (proto hvss.v1.LocalContactModel),
// built from one server step's result so the client can render the contact at 1 kHz between two
// server steps (client/render/local_contact_model.h evaluates it):
//   f(x) = f_ref + K (x - x_ref),   K = -k n n^T
// with
//   n     = the response force's direction (the force on the tool points out of the tissue),
//   k     = the scene's penalty stiffness (methods.penalty_stiffness_n_per_m): exact for the
//           penalty force; for the other force methods a first-order stand-in (their own tangent
//           stiffness is not exposed by the step yet),
//   x_ref = the tool centre the step used, f_ref = the step's response force,
//   contact point = x_ref - n (radius - penetration): the sphere's deepest point pushed back onto
//           the tissue surface (informative; the client does not use it).
// No contact, or a contact with no force (no direction to build n from): valid = false and the
// client fades its force to zero.

#include "hvss/v1/wire.pb.h"
#include "server/loop/simulation.h"

namespace hvss::network {

// Fills `out` (reused across steps: no allocation after the first call).
void fill_contact_model(const loop::StepResult& step, double stiffness_n_per_m,
                        double tool_radius_m, v1::LocalContactModel& out);

}  // namespace hvss::network
