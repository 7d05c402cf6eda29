#pragma once
// The local contact model the server sends with each Feedback (proto hvss.v1.LocalContactModel):
// a linearisation of the contact force around the tool position the server used, so the client can
// render a stiff contact at 1 kHz from a server running slower and arriving late:
//   f(x) = f_ref + K (x - x_ref)        (x: the CURRENT device position, evaluated every tick)
// K is 3x3 (N/m), usually -k n n^T for a contact of stiffness k with the unit normal n pointing out
// of the tissue towards the tool, so pressing in (x moving along -n) pushes back along +n.

#include "common/session/values.h"

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <vector>

namespace hvss::render {

// The value the server sends (common/session/values.h).
using LocalContactModel = session::ContactModel;

// Every number finite (an invalid model is checked too: it may still carry garbage).
bool is_finite(const LocalContactModel& model) noexcept;

// A plane wall through `point` with outward `normal` (normalised here) and stiffness k (N/m):
// K = -k n n^T, x_ref = point, f_ref = 0. For tests and the client's built-in local models.
LocalContactModel plane_model(const Eigen::Vector3d& point, const Eigen::Vector3d& normal,
                              double stiffness) noexcept;

// f = f0 + K x with an optional unilateral normal: one model, ready to evaluate at any x.
struct AffineForceField {
  Eigen::Vector3d f0 = Eigen::Vector3d::Zero();
  Eigen::Matrix3d K = Eigen::Matrix3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // zero: no unilateral rule

  static AffineForceField from(const LocalContactModel& model) noexcept;  // invalid -> zero field
  // Force at x with the unilateral rule; 0 when released.
  Eigen::Vector3d evaluate(const Eigen::Vector3d& x) const noexcept;
};

// Unilateral rule: tissue pushes, it never pulls. If the linearised force has a negative
// component along n (the tool has moved out past where the linearisation says the contact ends),
// the model is outside its range and the contact is RELEASED: f = 0 (not just the normal
// component removed: a tangential force with no normal load would be friction from nothing).
// For the usual K = -k n n^T with f_ref along n the force is along n, so it reaches 0 continuously
// at the release point. A model whose normal is zero has no unilateral rule (a pure force field).
//
// f(x) of one model, unilateral rule included (0 for an invalid model).
Eigen::Vector3d evaluate(const LocalContactModel& model, const Eigen::Vector3d& x) noexcept;

// Successive models are CROSS-FADED, not switched (ContactModelBlender), and what is cross-faded is
// each model's own unilateral, clamped force at the current position, not the models' affine
// fields: F(x) = sum_i w_i f_i(x), each f_i released on its own normal. A model that arrives far
// out of date (400 ms round trip, or a burst after jitter) and is evaluated far outside its range
// then fades in as the zero it says (released), not as the large pulling force its linearisation
// extrapolates there, which blended with the other models' fields would drag the blend past its
// release for a tick or two (docs/LATENCY.md, the 200 ms traces). Each model's increment is ramped
// in linearly over fade_ticks ticks (a moving average of the model stream, a box FIR of
// fade_ticks): w_i = r(age_i) - r(age_(i+1)), r(a) = min(1, a / fade_ticks), which is continuous in
// time (a new model enters with weight r(0) = 0), sums to one, and reaches exactly zero fade_ticks
// ticks after the model's successor arrived, so the blender keeps at most fade_ticks + 1 models.
// The x-dependence (the stiffness the user feels when moving) passes with no lag at all: a lag
// inside the stiff position loop would make the wall unstable.
//
// Cross-fades each newly set model in over fade_ticks ticks (see above). Per tick: tick() then
// evaluate(x). noexcept and no allocation after construction (room for fade_ticks + 1 models is
// reserved there); a value type.
class ContactModelBlender {
 public:
  // 32 ms at 1 kHz (8 server steps at 250 Hz). The fade is also a low-pass on the model stream:
  // with a box of 16 ticks the 200 ms runs bounce, with a box of 32 they do not (docs/LATENCY.md).
  static constexpr int kDefaultFadeTicks = 32;

  // Throws std::invalid_argument if fade_ticks < 1 (setup time). fade_ticks = 1 switches at once.
  explicit ContactModelBlender(int fade_ticks = kDefaultFadeTicks);

  // A new model fades in from this tick's force (an invalid model fades to no force).
  void set_target(const LocalContactModel& model) noexcept;
  void set_target(const AffineForceField& field) noexcept;
  // One servo tick of the fade.
  void tick() noexcept;
  // sum_i w_i f_i(x), each f_i with its own unilateral rule.
  Eigen::Vector3d evaluate(const Eigen::Vector3d& x) const noexcept;
  // Drop to no force at once (a fault).
  void reset() noexcept;

  // Fade progress of the newest model, 1 when settled.
  double weight() const noexcept;
  int fade_ticks() const noexcept { return fade_ticks_; }
  // Models with a non-zero weight (1 .. fade_ticks + 1; the first is the settled base).
  std::size_t models() const noexcept { return fields_.size(); }

 private:
  struct Entry {
    AffineForceField field;
    int age = 0;  // ticks since it was set, saturated at fade_ticks
  };
  double ramp(int age) const noexcept { return static_cast<double>(age) / fade_ticks_; }

  int fade_ticks_;
  std::vector<Entry> fields_;  // oldest first; fields_[0] counts as fully faded in
};

}  // namespace hvss::render
