#pragma once
// The local contact model the server sends with each Feedback (session::ContactModel, on the wire
// hvss.v1.LocalContactModel), built from one server step's result so the client can render the
// contact at 1 kHz between two server steps (client/render/local_contact_model.h evaluates it):
//   f(x) = f_ref + K (x - x_ref),   K = -S
// with
//   x_ref = the tool centre the step used, f_ref = the step's response force,
//   n     = the response force's direction (the force on the tool points out of the tissue),
//   S     = the force method's own local stiffness (symmetric, 0 <= S <= D, N/m), estimated by
//           ContactStiffnessEstimator below,
//   contact point = x_ref - n (radius - penetration): the sphere's deepest point pushed back onto
//           the tissue surface (informative; the client does not use it).
// No contact, or a contact with no force (no direction to build n from): valid = false and the
// client fades its force to zero.
//
// Where S comes from: what the client needs is how the server's force will change over the
// next round trip as the tool moves, which with a network in between is tens to hundreds of
// milliseconds of motion, not one step. By default (StiffnessSource::bounded) S is therefore the
// least-squares secant of the force over the tool's recent motion below -- the quasi-static
// slope, tissue relaxation included -- with its normal stiffness n^T S n bounded above by the
// force method's own tangent when the method reports one (loop::StepResult::tool_stiffness, from
// ForceMethod::tool_stiffness: penalty, the sum of its contacts' k r r^T / k b n n^T; insert
// spring, k per sticking spring and k across the slip direction per slipping one): that tangent
// holds the tissue frozen, so the relaxed slope cannot exceed it. The frozen tangent itself
// (StiffnessSource::method) predicts one step well but a round trip badly: stroking along the
// tumour, the penalty contact's tangent leans with the force direction while the dimple travels
// with the tool, so a delayed model releases a contact the server still holds (docs/LATENCY.md
// compares the two sources under delay). Deformable model: no tangent (its frozen-state
// tangent is 0; the felt stiffness is the tissue's compliance), the secant alone. The secant,
// from what every method gives, (tool, force) per step:
//   minimise  sum_i w_i |df_i - K dx_i|^2 + lambda |K - K_0|^2      (dx_i, df_i: step to step)
//   K = (A + lambda K_0)(B + lambda I)^-1,  A = sum w df dx^T,  B = sum w dx dx^T
//  * forgetting by DISTANCE travelled, w = exp(-(travel since the sample) / memory_m), not by time:
//    a tool held still keeps the stiffness it last measured instead of decaying to the prior, and
//    the estimate describes the last ~memory_m of travel (the contact's current state);
//  * the ridge lambda = prior_weight_m^2 pulls towards K_0 = -k_0 n n^T (the scene's penalty
//    stiffness along the normal) in every direction the motion has not excited: pressing straight
//    in measures the normal stiffness and leaves the tangential one at the prior's zero. The ridge
//    also makes force changes with next to no motion (tissue relaxing, springs inserted while the
//    tool rests) weigh next to nothing, instead of dividing by a vanishing dx;
//  * symmetrised (a conservative force field has a symmetric Jacobian; the asymmetric part is
//    friction/drag and noise, and an asymmetric K can inject energy in a closed loop);
//  * projected so that 0 <= S <= D in the positive-semidefinite order, D = diag(device limits):
//    the eigenvalues of D^-1/2 S D^-1/2 are clamped to [0, 1]. Lower bound: tissue never pulls
//    the tool in with a negative stiffness (a negative S is an unstable spring on the device).
//    Upper bound: the PHANToM Desktop renders at most 1.86 / 2.35 / 1.48 N/mm on x / y / z
//    (client/device/haptic_device.h); a rank-one S = s v v^T then gets at most
//    1 / (v^T D^-1 v), i.e. 1.48 N/mm along z up to 2.35 N/mm along y, and no displacement x sees
//    more than x^T D x of stiffness energy. (Scene axes are device axes, client/app/main.cc.)
//    The client's map step (Eq. 1) then scales forces down into the 0-2 N range, which only lowers
//    the stiffness felt.
// The estimator resets whenever the contact is lost, so a new contact starts from the prior.

#include "common/session/values.h"
#include "server/loop/simulation.h"

#include <Eigen/Core>

namespace hvss::session {

// Which stiffness the model carries (see "Where S comes from" above).
enum class StiffnessSource {
  method,   // the force method's own tangent when it has one, else the secant
  secant,   // the secant always
  bounded,  // the secant, its normal stiffness at most the method's tangent's (the default)
};

struct ContactStiffnessSettings {
  StiffnessSource source = StiffnessSource::bounded;
  double prior_n_per_m = 300;  // k_0 along the normal until motion has informed the estimate
  double memory_m = 1e-3;      // travel over which old samples fade (e^-1)
  // sqrt(lambda): the prior weighs as much as one step of this much motion. Small, because the
  // data's weight B grows like memory_m * step length (~60 steps of 16 um: 6e-9 m^2 = 80 um
  // squared): the bias towards K_0 is then ~2 % at 10 mm/s on a 500 Hz server and ~15 % at
  // 1 mm/s. Force noise with no motion still weighs nothing (it enters as df dx^T).
  double prior_weight_m = 1e-5;
  // The device's rated stiffness per axis (PHANToM Desktop: 1.86 / 2.35 / 1.48 N/mm).
  Eigen::Vector3d device_max_n_per_m{1860.0, 2350.0, 1480.0};
};

// The symmetric part of S projected into 0 <= S <= diag(device_max) (see above). Pure.
Eigen::Matrix3d project_to_device(const Eigen::Matrix3d& s,
                                  const Eigen::Vector3d& device_max_n_per_m);

// Fed once per server step (the simulation thread); fixed-size Eigen only, no allocation.
class ContactStiffnessEstimator {
 public:
  explicit ContactStiffnessEstimator(ContactStiffnessSettings settings = {});

  // Takes this step's (tool, force, contact) and returns S for it (zero when there is no
  // valid contact).
  const Eigen::Matrix3d& update(const loop::StepResult& step);
  const Eigen::Matrix3d& stiffness() const { return s_; }
  void reset();

  const ContactStiffnessSettings& settings() const { return settings_; }

 private:
  ContactStiffnessSettings settings_;
  bool have_previous_ = false;
  Eigen::Vector3d x_prev_ = Eigen::Vector3d::Zero(), f_prev_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d a_ = Eigen::Matrix3d::Zero(), b_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d s_ = Eigen::Matrix3d::Zero();
};

// Below this force magnitude the direction is noise: no valid contact model.
inline constexpr double kMinContactForceN = 1e-6;

// The model of one step with K = -stiffness (invalid without a contact force).
ContactModel contact_model(const loop::StepResult& step, const Eigen::Matrix3d& stiffness,
                           double tool_radius_m);

}  // namespace hvss::session
