#pragma once
// The stiffness the device actually renders from a local contact model, kept within what the
// device can render: the map step's gain times the model's stiffness stays within the device's
// rated stiffness (limit_stiffness()).
//
// The server projects the model's stiffness S = -K into the device's rated limits D
// (server/session/feedback_model.h: 0 <= S <= D, PHANToM Desktop 1.86 / 2.35 / 1.48 N/mm). But
// the client does not render f(x) = f_ref + K (x - x_ref): it renders map(f(x)), the map step of
// Eq. 1 (common/haptics/force_map.h), whose Jacobian is up to its slope at zero
//   s0 = 2T / (pi k c)
// (|F_out| = (2T/pi) atan(|F|/(kc)) is concave, so both its slope and its gain |F_out|/|F| are
// <= s0). With the adaptive commonForce c following the scene's forces, s0 is 10 and more on a
// scene whose contact forces are tens of mN (c = 30 mN: s0 = 10.6), so the felt stiffness s0 S
// would reach 15 N/mm, ten times the device's rating, and the tool would bounce on the tumour
// (docs/LATENCY.md).

#include "client/render/local_contact_model.h"

#include <Eigen/Core>

namespace hvss::render {

// lambda_max(D^-1/2 sym(-K) D^-1/2): the model's stiffness as a fraction of the device's (1 =
// at the limit along some direction). 0 for an invalid model or a non-positive limit.
double stiffness_fraction(const LocalContactModel& model,
                          const Eigen::Vector3d& max_stiffness_n_per_m) noexcept;

// limit_stiffness() scales the model's K by the largest sigma in (0, 1] with
//   gain * sigma * S <= D   (positive-semidefinite order),
// i.e. sigma = min(1, 1 / (gain * lambda_max(D^-1/2 S D^-1/2))), keeping f_ref, x_ref and the
// normal: the force at the server's reference point stays exactly the server's, only the slope
// around it is softened. The server's next models carry whatever the softer slope leaves out, so
// the wall is still felt at its true depth, one model update later. A uniform scale keeps the
// stiffness's directions (a normal-only contact stays normal-only).
//
// Pure, noexcept, no allocation (fixed-size Eigen). A non-finite or non-positive gain, or a
// model that is not finite, is returned unchanged (the servo loop rejects non-finite models).
LocalContactModel limit_stiffness(const LocalContactModel& model, double gain,
                                  const Eigen::Vector3d& max_stiffness_n_per_m) noexcept;

}  // namespace hvss::render
