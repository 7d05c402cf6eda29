#include "client/servo/force_safety.h"

#include <cmath>
#include <stdexcept>

namespace hvss::servo {

ForceSafety::ForceSafety(const ForceSafetyConfig& config)
    : config_(config), max_step_(config.max_rate * config.period * 1e3) {
  auto ok = [](double v) { return std::isfinite(v) && v > 0; };
  if (!ok(config.max_force) || !ok(config.max_rate) || !ok(config.period))
    throw std::invalid_argument("ForceSafety: max_force, max_rate and period must be > 0");
}

Eigen::Vector3d ForceSafety::apply(const Eigen::Vector3d& force) noexcept {
  if (!force.allFinite()) {
    ++non_finite_;
    return fault();
  }
  Eigen::Vector3d f = force;
  const double norm = f.norm();
  if (norm > config_.max_force) {
    ++clamped_;
    f *= config_.max_force / norm;
  }
  const Eigen::Vector3d change = f - last_;
  const double step = change.norm();
  if (step > max_step_) {
    ++rate_limited_;
    f = last_ + change * (max_step_ / step);
  }
  last_ = f;
  return f;
}

Eigen::Vector3d ForceSafety::fault() noexcept {
  last_.setZero();
  return last_;
}

}  // namespace hvss::servo
