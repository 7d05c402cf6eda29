#include "client/device/simulated_phantom.h"

#include <cmath>
#include <stdexcept>

namespace hvss::device {
namespace {

constexpr double kMm = 1e3;  // mm per m

bool positive(double v) { return std::isfinite(v) && v > 0; }

}  // namespace

SimulatedPhantom::SimulatedPhantom(const SimulatedPhantomConfig& config, TargetPath target)
    : config_(config), target_(std::move(target)) {
  const auto& h = config_.hand;
  if (!positive(config_.servo_period) || !positive(config_.apparent_mass) ||
      !positive(config_.peak_force) || !positive(config_.continuous_force) ||
      !positive(config_.thermal_time_constant) || !(config_.coulomb_friction >= 0) ||
      !(config_.viscous_damping >= 0) || !(config_.position_resolution >= 0) ||
      (h.attached && (!positive(h.mass) || !(h.stiffness >= 0) || !(h.damping_ratio >= 0))))
    throw std::invalid_argument("SimulatedPhantom: masses, period and limits must be > 0");
  mass_ = config_.apparent_mass + (h.attached ? h.mass : 0.0);
  hand_damping_ = h.attached ? 2.0 * h.damping_ratio * std::sqrt(h.stiffness * mass_) : 0.0;
  const auto box = limits().workspace;
  lo_mm_ = box.min() * kMm;
  hi_mm_ = box.max() * kMm;
  position_mm_ = (config_.initial_position * kMm).cwiseMax(lo_mm_).cwiseMin(hi_mm_);
  velocity_mm_s_.setZero();
  target_mm_ = previous_target_mm_ = target_mm(0.0);
}

DeviceLimits SimulatedPhantom::limits() const {
  DeviceLimits l = phantom_desktop_limits();
  l.max_force = config_.peak_force;
  l.continuous_force = config_.continuous_force;
  return l;
}

Eigen::Vector3d SimulatedPhantom::target_mm(double t) const noexcept {
  if (!target_) return config_.initial_position * kMm;
  // The path is user code; a throwing or non-finite path holds the hand still rather than
  // stopping the servo loop.
  try {
    const Eigen::Vector3d p = target_(t);
    if (p.allFinite()) return p * kMm;
  } catch (...) {
  }
  return target_mm_;
}

DeviceState SimulatedPhantom::read() noexcept {
  DeviceState s;
  Eigen::Vector3d p = position_mm_;
  if (config_.position_resolution > 0) {
    const double q = config_.position_resolution * kMm;
    p = (p / q).array().round().matrix() * q;
  }
  s.position = p / kMm;
  s.velocity = velocity_mm_s_ / kMm;
  s.time = time_;
  return s;
}

void SimulatedPhantom::write(const Eigen::Vector3d& force) noexcept {
  const double dt = config_.servo_period;

  // Amplifier: non-finite -> nothing, peak clamp (vector norm), thermal derating.
  Eigen::Vector3d f = force.allFinite() ? force : Eigen::Vector3d::Zero();
  const double norm = f.norm();
  if (norm > config_.peak_force) f *= config_.peak_force / norm;
  const double rms = force_rms();
  derated_ = rms > config_.continuous_force;
  const double limited = f.norm();
  if (derated_ && limited > config_.continuous_force) f *= config_.continuous_force / limited;
  applied_ = f;
  const double decay = std::exp(-dt / config_.thermal_time_constant);
  mean_square_force_ = decay * mean_square_force_ + (1.0 - decay) * f.squaredNorm();

  // Hand: spring + damper towards the target (target velocity by backward difference).
  time_ += dt;
  previous_target_mm_ = target_mm_;
  target_mm_ = target_mm(time_);
  hand_force_.setZero();
  if (config_.hand.attached) {
    const Eigen::Vector3d target_velocity = (target_mm_ - previous_target_mm_) / dt;
    hand_force_ = (config_.hand.stiffness * (target_mm_ - position_mm_) +
                   hand_damping_ * (target_velocity - velocity_mm_s_)) /
                  kMm;
  }

  // Semi-implicit Euler in mm: velocity first (forces held over the period), then friction
  // (implicit viscous; Coulomb as a stopping impulse), then position.
  velocity_mm_s_ += dt * (applied_ + hand_force_) / mass_ * kMm;
  velocity_mm_s_ /= 1.0 + dt * config_.viscous_damping / mass_;
  const double coulomb_dv = dt * config_.coulomb_friction / mass_ * kMm;
  const double speed = velocity_mm_s_.norm();
  if (speed <= coulomb_dv)
    velocity_mm_s_.setZero();
  else
    velocity_mm_s_ *= (speed - coulomb_dv) / speed;
  position_mm_ += dt * velocity_mm_s_;

  // Mechanical stops: rigid, inelastic.
  for (int a = 0; a < 3; ++a) {
    if (position_mm_[a] < lo_mm_[a]) {
      position_mm_[a] = lo_mm_[a];
      velocity_mm_s_[a] = std::max(velocity_mm_s_[a], 0.0);
    } else if (position_mm_[a] > hi_mm_[a]) {
      position_mm_[a] = hi_mm_[a];
      velocity_mm_s_[a] = std::min(velocity_mm_s_[a], 0.0);
    }
  }
}

double SimulatedPhantom::force_rms() const noexcept { return std::sqrt(mean_square_force_); }

double SimulatedPhantom::kinetic_energy() const noexcept {
  return 0.5 * mass_ * (velocity_mm_s_ / kMm).squaredNorm();
}

}  // namespace hvss::device
