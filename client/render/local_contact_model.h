#pragma once
// The local contact model the server sends with each Feedback (proto hvss.v1.LocalContactModel):
// a linearisation of the contact force around the tool position the server used, so the client can
// render a stiff contact at 1 kHz from a server running slower and arriving late:
//   f(x) = f_ref + K (x - x_ref)        (x: the CURRENT device position, evaluated every tick)
// K is 3x3 (N/m), usually -k n n^T for a contact of stiffness k with the unit normal n pointing out
// of the tissue towards the tool, so pressing in (x moving along -n) pushes back along +n.
//
// Unilateral rule: tissue pushes, it never pulls. If the linearised force has a negative
// component along n (the tool has moved out past where the linearisation says the contact ends),
// the model is outside its range and the contact is RELEASED: f = 0 (not just the normal
// component removed: a tangential force with no normal load would be friction from nothing).
// For the usual K = -k n n^T with f_ref along n the force is along n, so it reaches 0 continuously
// at the release point. A model whose normal is zero has no unilateral rule (a pure force field).
//
// Successive models are CROSS-FADED, not switched (ContactModelBlender): both are affine in x, so
// the blend (1 - a) f_old(x) + a f_new(x) is again affine, f0 + K x, and a fade that restarts
// because yet another model arrived starts from the exact current blend. The unilateral rule is
// applied once, to the blend, with the blended normal. The weight a goes 0 -> 1 in fade_ticks
// ticks, so a jump between models (f_ref, x_ref, K or n) becomes a ramp while the x-dependence
// (the stiffness the user feels when moving) passes with no lag at all: a lag inside the stiff
// position loop would make the wall unstable.
//
// The value type is trivially copyable (std::array, not Eigen) because it crosses threads in a
// concurrency::TripleBuffer.

#include <Eigen/Core>

#include <array>

namespace hvss::render {

struct LocalContactModel {
  bool valid = false;                          // false: no contact (the client fades to no force)
  std::array<double, 3> contact_point{};       // p, m, on the tissue surface (informative)
  std::array<double, 3> normal{};              // n, unit, out of the tissue
  std::array<double, 9> stiffness{};           // K, row-major, N/m
  std::array<double, 3> reference_position{};  // x_ref, m
  std::array<double, 3> reference_force{};     // f_ref, N

  Eigen::Vector3d p() const noexcept {
    return {contact_point[0], contact_point[1], contact_point[2]};
  }
  Eigen::Vector3d n() const noexcept { return {normal[0], normal[1], normal[2]}; }
  Eigen::Vector3d x_ref() const noexcept {
    return {reference_position[0], reference_position[1], reference_position[2]};
  }
  Eigen::Vector3d f_ref() const noexcept {
    return {reference_force[0], reference_force[1], reference_force[2]};
  }
  Eigen::Matrix3d K() const noexcept;  // row-major array -> matrix
};

// Every number finite (an invalid model is checked too: it may still carry garbage).
bool is_finite(const LocalContactModel& model) noexcept;

// A plane wall through `point` with outward `normal` (normalised here) and stiffness k (N/m):
// K = -k n n^T, x_ref = point, f_ref = 0. For tests and the client's built-in local models.
LocalContactModel plane_model(const Eigen::Vector3d& point, const Eigen::Vector3d& normal,
                              double stiffness) noexcept;

// f = f0 + K x with an optional unilateral normal: the form models are blended in.
struct AffineForceField {
  Eigen::Vector3d f0 = Eigen::Vector3d::Zero();
  Eigen::Matrix3d K = Eigen::Matrix3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // zero: no unilateral rule

  static AffineForceField from(const LocalContactModel& model) noexcept;  // invalid -> zero field
  // Force at x with the unilateral rule; 0 when released.
  Eigen::Vector3d evaluate(const Eigen::Vector3d& x) const noexcept;
  // (1 - a) from + a to, the normal blended and renormalised (to's normal if they cancel).
  static AffineForceField blend(const AffineForceField& from, const AffineForceField& to,
                                double a) noexcept;
};

// f(x) of one model, unilateral rule included (0 for an invalid model).
Eigen::Vector3d evaluate(const LocalContactModel& model, const Eigen::Vector3d& x) noexcept;

// Cross-fades from the current force field to each newly set model over fade_ticks ticks.
// Per tick: tick() then evaluate(x). noexcept, no allocation; a plain value type.
class ContactModelBlender {
 public:
  static constexpr int kDefaultFadeTicks = 16;  // 16 ms at 1 kHz: several server steps

  // Throws std::invalid_argument if fade_ticks < 1 (setup time). fade_ticks = 1 switches at once.
  explicit ContactModelBlender(int fade_ticks = kDefaultFadeTicks);

  // A new model: fade from the current blend to it (an invalid model fades to no force).
  void set_target(const LocalContactModel& model) noexcept;
  void set_target(const AffineForceField& field) noexcept;
  // One servo tick of the fade.
  void tick() noexcept;
  Eigen::Vector3d evaluate(const Eigen::Vector3d& x) const noexcept { return current_.evaluate(x); }
  // Drop to no force at once (a fault).
  void reset() noexcept;

  const AffineForceField& current() const noexcept { return current_; }
  double weight() const noexcept { return weight_; }  // fade progress, 1 when settled
  int fade_ticks() const noexcept { return fade_ticks_; }

 private:
  int fade_ticks_;
  AffineForceField from_, to_, current_;
  int step_;
  double weight_ = 1.0;
};

}  // namespace hvss::render
