#pragma once
// Passivity observer (PO) and passivity controller (PC) on the device port, after Hannaford & Ryu,
// "Time-domain passivity control of haptic interfaces", IEEE T-RO 18(1), 2002.
//
// Everything between the hand and the server -- the local model, its cross-fades, the network
// delay, the watchdog -- is one one-port seen from the device. It is passive if it never gives
// back more energy than the hand put in. The PO measures that energy every tick, and when the
// port has generated energy the PC adds just enough damping to dissipate it. Observer, controller
// and their bounds are stated above PassivityController.

#include <Eigen/Core>

#include <cstdint>

namespace hvss::servo {

struct PassivityConfig {
  double period_s = 1e-3;   // servo period dT
  double max_force = 7.9;   // N (the device's peak force)
  double min_speed = 1e-4;  // m/s; below it no damping is added
  double max_damping = 80;  // N s/m cap on alpha; 0: no cap (only the force bound)
};

// Sign convention. F is the force the device applies to the hand (what device.write() gets), v
// the device velocity. The hand pushes on the port with -F, so the power flowing INTO the virtual
// side is -F.v, and the observed energy (H&R's passivity observer, sampled with period dT) is
//     E(n) = sum_{k<=n} -F_out(k-1) . v(k) dT        (J; E >= 0: passive so far)
// A wall F = -k x gives E = k x^2 / 2 >= 0 (stored, given back on release); a damper
// F = -b v gives E = b sum |v|^2 dT (dissipated); a delayed wall or a negative damper drive E < 0.
//
// Observer, sampled exactly: at tick n the interval (n-1, n] has just ended. Over it the device
// held F_out(n-1) (zero-order hold) and moved by v(n) dT (v(n): the mean velocity over the
// interval, what a backward-difference velocity is), so
//     E(n) = E(n-1) - F_out(n-1) . v(n) dT
// is the exact energy that went into the port. (Booking F(n) . v(n) instead, with the force of
// the coming interval, misses the energy a sampled element injects between samples: a zero-order
// held wall F = -k x is then "passive" in the observer's books while it is in fact active by
// (k/2) sum dx^2 (Colgate & Schenkel 1997), and a large PC damping itself becomes active unseen.)
//
// Controller (H&R's PC for impedance causality: velocity in, force out). With the requested
// force F(n), the energy after the coming interval, if v persists, is E'(n) = E(n) - F(n).v(n) dT.
// If E'(n) < 0, a damping
//     alpha(n) = -E'(n) / (dT |v(n)|^2)                (N s/m, >= 0)
// is added, F_out = F - alpha v, which dissipates -E'(n) if v persists. The damping acts along v
// only: it never pushes the hand, it resists its motion. What the prediction misses (v changes
// within a tick) is booked by the observer on the next tick and corrected then, so E dips below
// zero by at most max_force |dv| dT.
//
// Bounds (the PO/PC papers leave them to the implementation):
//  * |F_out| <= max_force (the device's peak force). F is first clamped to max_force (direction
//    kept, the same rule as force_safety.h, which then has nothing to clamp), and alpha is capped
//    at the largest value with |F - alpha v| <= max_force: the positive root of
//    |v|^2 a^2 - 2 (F.v) a + |F|^2 - max_force^2 = 0. What is not dissipated now stays in E < 0
//    and is dissipated on the next ticks (the deficit is carried, never forgotten).
//  * alpha <= max_damping. A damper sampled with a zero-order hold is itself active above
//    b = 2 m / dT (m: the moving mass): 90 N s/m for the PHANToM's 45 g tip at 1 kHz with nobody
//    holding it. The default 80 N s/m stays below that; 0 lifts the cap (tests of the bound).
//  * |v| < min_speed: alpha = 0. alpha grows like 1/|v|^2 and the force alpha |v| like 1/|v|:
//    at a standstill (v = 0 exactly: no NaN) the port exchanges no energy anyway, and near it a
//    damper would turn encoder noise into force pulses.
//
// If a later stage changes the force (the rate limit of force_safety), call written() with what
// the device actually got: the observer books the force really held. noexcept, no allocation.
class PassivityController {
 public:
  // Throws std::invalid_argument for a non-finite or non-positive period, max_force, a negative
  // min_speed or max_damping (setup time).
  explicit PassivityController(const PassivityConfig& config = {});

  // One tick: the requested device force and the device velocity; returns the force to write.
  // A non-finite force is passed through untouched (force_safety zeroes it), and with a
  // non-finite velocity the clamped force is returned; neither touches the energy.
  Eigen::Vector3d apply(const Eigen::Vector3d& force, const Eigen::Vector3d& velocity) noexcept;
  // The force actually written this tick, if a later stage changed apply()'s result.
  void written(const Eigen::Vector3d& force) noexcept;
  // Energy back to zero (a new session, a reconnect that starts a new contact).
  void reset() noexcept;

  double energy() const noexcept { return energy_; }  // E(n), J
  // -sum F.v dT of the requested forces: what the virtual side would have done without the PC.
  double environment_energy() const noexcept { return environment_; }
  double dissipated_energy() const noexcept { return dissipated_; }  // sum alpha |v|^2 dT, J
  double damping() const noexcept { return alpha_; }                 // alpha of the last tick
  bool active() const noexcept { return alpha_ > 0; }
  std::uint64_t active_ticks() const noexcept { return active_ticks_; }
  std::uint64_t limited_ticks() const noexcept { return limited_ticks_; }  // alpha capped
  const PassivityConfig& config() const noexcept { return config_; }

 private:
  PassivityConfig config_;
  double energy_ = 0, environment_ = 0, dissipated_ = 0, alpha_ = 0;
  Eigen::Vector3d last_out_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_request_ = Eigen::Vector3d::Zero();
  bool held_ = false;  // a force is held from the previous tick
  std::uint64_t active_ticks_ = 0, limited_ticks_ = 0;
};

}  // namespace hvss::servo
