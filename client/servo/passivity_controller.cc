#include "client/servo/passivity_controller.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hvss::servo {
namespace {

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("PassivityConfig: ") + what);
}

const PassivityConfig& checked(const PassivityConfig& c) {
  require(std::isfinite(c.period_s) && c.period_s > 0, "period_s must be finite and > 0");
  require(std::isfinite(c.max_force) && c.max_force > 0, "max_force must be finite and > 0");
  require(std::isfinite(c.min_speed) && c.min_speed >= 0, "min_speed must be finite and >= 0");
  require(std::isfinite(c.max_damping) && c.max_damping >= 0,
          "max_damping must be finite and >= 0");
  return c;
}

}  // namespace

PassivityController::PassivityController(const PassivityConfig& config)
    : config_(checked(config)) {}

Eigen::Vector3d PassivityController::apply(const Eigen::Vector3d& force,
                                           const Eigen::Vector3d& v) noexcept {
  alpha_ = 0;
  if (!force.allFinite()) return force;
  Eigen::Vector3d f = force;
  const double fmax = config_.max_force;
  if (const double n = f.norm(); n > fmax) f *= fmax / n;
  if (!v.allFinite()) return f;

  const double dt = config_.period_s;
  const double vv = v.squaredNorm();
  // Observer: the interval that just ended, exactly -- the force held over it (zero-order hold)
  // times the displacement v dT over it.
  if (held_) {
    environment_ -= last_request_.dot(v) * dt;
    dissipated_ -= (last_out_ - last_request_).dot(v) * dt;
    energy_ -= last_out_.dot(v) * dt;
  }
  // Controller: the energy after the coming interval if F is held over it and v persists.
  const double fv = f.dot(v);
  const double predicted = energy_ - fv * dt;
  if (predicted < 0 && std::sqrt(vv) >= config_.min_speed && vv > 0) {
    double alpha = -predicted / (dt * vv);  // H&R: dissipates -E'(n) if v persists
    // Largest alpha keeping |F - alpha v| <= fmax (|F| <= fmax, so the discriminant is >= 0).
    const double disc = std::max(0.0, fv * fv - vv * (f.squaredNorm() - fmax * fmax));
    double cap = (fv + std::sqrt(disc)) / vv;
    if (config_.max_damping > 0) cap = std::min(cap, config_.max_damping);
    if (alpha > cap) {
      alpha = std::max(0.0, cap);
      ++limited_ticks_;
    }
    alpha_ = alpha;
    if (alpha > 0) ++active_ticks_;
  }
  const Eigen::Vector3d out = f - alpha_ * v;
  last_request_ = f;
  last_out_ = out;
  held_ = true;
  return out;
}

void PassivityController::written(const Eigen::Vector3d& force) noexcept {
  // The force the device holds over the coming interval is what the next observation books.
  if (held_ && force.allFinite()) last_out_ = force;
}

void PassivityController::reset() noexcept {
  energy_ = environment_ = dissipated_ = alpha_ = 0;
  last_out_.setZero();
  last_request_.setZero();
  held_ = false;
}

}  // namespace hvss::servo
