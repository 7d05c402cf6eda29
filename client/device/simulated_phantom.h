#pragma once
// A simulated PHANToM Desktop held by a simulated hand, so the servo loop runs closed-loop with no
// hardware: the force the loop renders moves the device, the hand pulls it along a scripted path,
// and a too-stiff or delayed rendering shows up as a growing oscillation just as on the real
// device. Deterministic: one write() advances the simulation by exactly one servo period. The
// device, hand and integration models are stated above SimulatedPhantom.

#include "client/device/haptic_device.h"

#include <functional>

namespace hvss::device {

// Where the hand wants the tool tip at time t (s), m in the device frame.
using TargetPath = std::function<Eigen::Vector3d(double t)>;

struct HandConfig {
  bool attached = true;        // false: nobody holds the stylus (no hand force, no hand mass)
  double mass = 0.30;          // kg, moves with the tip (firm grip)
  double stiffness = 450.0;    // N/m, arm + grip, pulling towards the target
  double damping_ratio = 0.6;  // zeta over (device + hand) mass
};

struct SimulatedPhantomConfig {
  double servo_period = 1e-3;                                  // s advanced per write()
  double apparent_mass = 0.045;                                // kg
  double coulomb_friction = 0.04;                              // N
  double viscous_damping = 0.02;                               // N s/m
  double peak_force = 7.9;                                     // N
  double continuous_force = 1.75;                              // N RMS
  double thermal_time_constant = 20.0;                         // s
  double position_resolution = 0.023e-3;                       // m, encoder quantum (0: exact)
  Eigen::Vector3d initial_position = Eigen::Vector3d::Zero();  // m
  HandConfig hand;
};

// Device (SensAble PHANToM Desktop specification sheet; the figures docs/PAPER.md quotes):
//  * workspace 160 W x 120 H x 120 D mm centred on the origin of the device frame (HD convention:
//    x right, y up, z towards the user). The mechanical stops are a rigid, perfectly inelastic
//    wall: the position is clamped to the box and the velocity into the wall is removed;
//  * 7.9 N peak force (vector norm; the sheet gives it at the nominal position), 1.75 N continuous.
//    Continuous is a thermal limit, modelled as a first-order "motor heat" state: the mean square
//    applied force with time constant thermal_time_constant (20 s, an assumption of the order of
//    small DC motor winding time constants). While its root exceeds the continuous force the
//    amplifier clamps the output magnitude to the continuous force, so a sustained push converges
//    to 1.75 N RMS (from above: once hot, the clamp holds) and short peaks up to 7.9 N pass while
//    the motors are cool. A 3.5 N push is derated after ~7 s, a 7 N one after ~1.3 s. (The real HD
//    API reports a motor-temperature error and cuts force instead; derating keeps the simulated
//    loop closed and is the gentler failure.)
//  * apparent mass at the tip 45 g, isotropic (the sheet's "inertia ~45 g");
//  * friction: Coulomb 0.04 N (the sheet lists backdrive friction < 0.06 N; we take a typical value
//    below the bound) and viscous 0.02 N s/m (not on the sheet: a small assumed value; it is two
//    orders below the hand's damping, so results do not depend on it). Coulomb friction is applied
//    as an impulse that can stop the tool (stick) but never reverse it, which is exact for the
//    semi-implicit step and has no chattering at zero velocity;
//  * encoders: positions are quantised to 0.023 mm (the sheet's > 1100 dpi nominal resolution);
//    velocity is the simulated velocity (HD's own is a filtered difference; ideal here).
// Units: like the HD API the simulated mechanism works in mm and mm/s internally; read() and
// write() convert to and from SI (device back-ends convert; the rest of hvss is SI).
//
// Hand: the hand grips the stylus firmly, so its mass moves with the tip, and the arm pulls the
// grip towards the scripted target with a spring and a damper (a second-order tracking model):
//   F_hand = k (x_target - x) + b (v_target - v),  moving mass M = m_device + m_hand.
// Defaults m_hand = 0.30 kg, k = 450 N/m, damping ratio zeta = 0.6 over M (b = 2 zeta sqrt(k M)
// = 15 N s/m): inside the ranges used for a relaxed pen grip in haptics stability studies (hand
// mass 0.1-0.4 kg, stiffness a few hundred N/m, zeta 0.3-0.8; cf. the wrist/hand impedance
// identifications of Hajian & Howe 1997 and Kuchenbecker, Park & Niemeyer 2003). They are chosen,
// not fitted to a subject: tests that need a harsher hand set their own (e.g. zeta -> 0).
// The hand's damping is what dissipates the energy a sampled stiff wall injects, exactly as with
// a real user, so stability results depend on it: see tests/unit/client/servo_loop_test.cc.
//
// Integration: semi-implicit (symplectic) Euler at the servo period, force held over the period
// (zero-order hold, like a real amplifier between two servo ticks): v += dt F/M, friction, then
// x += dt v, then the workspace wall.
class SimulatedPhantom final : public HapticDevice {
 public:
  // Throws std::invalid_argument for non-positive masses, period or limits (setup time). An empty
  // target means "hold the initial position".
  SimulatedPhantom(const SimulatedPhantomConfig& config, TargetPath target);

  DeviceState read() noexcept override;
  void write(const Eigen::Vector3d& force) noexcept override;
  DeviceLimits limits() const override;
  std::string_view name() const override { return "sim"; }

  // Introspection for tests and summaries (SI units).
  double time() const noexcept { return time_; }
  Eigen::Vector3d true_position() const noexcept { return position_mm_ * 1e-3; }
  Eigen::Vector3d true_velocity() const noexcept { return velocity_mm_s_ * 1e-3; }
  Eigen::Vector3d target_position() const noexcept { return target_mm_ * 1e-3; }
  const Eigen::Vector3d& applied_force() const noexcept { return applied_; }  // after limits, N
  const Eigen::Vector3d& hand_force() const noexcept { return hand_force_; }  // N
  double force_rms() const noexcept;                                          // thermal state, N
  bool thermally_limited() const noexcept { return derated_; }
  double moving_mass() const noexcept { return mass_; }           // kg
  double hand_damping() const noexcept { return hand_damping_; }  // N s/m
  // Kinetic energy of the moving mass, J.
  double kinetic_energy() const noexcept;

 private:
  Eigen::Vector3d target_mm(double t) const noexcept;

  SimulatedPhantomConfig config_;
  TargetPath target_;
  double mass_;          // kg, device (+ hand)
  double hand_damping_;  // N s/m
  Eigen::Vector3d lo_mm_, hi_mm_;
  double time_ = 0;
  Eigen::Vector3d position_mm_, velocity_mm_s_;
  Eigen::Vector3d target_mm_, previous_target_mm_;
  Eigen::Vector3d applied_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d hand_force_ = Eigen::Vector3d::Zero();
  double mean_square_force_ = 0;  // N^2, thermal state
  bool derated_ = false;
};

}  // namespace hvss::device
