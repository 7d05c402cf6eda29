#include "common/haptics/force_map.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace hvss::haptics {
namespace {

constexpr double kPi = std::numbers::pi;

bool positive_finite(double x) { return std::isfinite(x) && x > 0.0; }

}  // namespace

Eigen::Vector3d PrintedForceMap::apply(const Eigen::Vector3d& f) const noexcept {
  // Eq. 1 verbatim. Deliberately no guards: the defects (sign flip below pi, 0/0 at zero) are what
  // this class exists to show.
  const double force_max = f.cwiseAbs().maxCoeff();
  const double arc = std::atan((force_max - kPi) / (4.0 * common_force_));
  Eigen::Vector3d scaled;
  for (int a = 0; a < 3; ++a) {
    scaled[a] = 2.0 * f[a] * arc * force_threshold_ / (kPi * force_max);
  }
  return scaled;
}

ForceMap::ForceMap(const ForceMapConfig& config)
    : force_threshold_(config.force_threshold),
      common_force_(config.common_force),
      softness_(config.softness),
      knee_(config.softness * config.common_force) {
  if (!positive_finite(force_threshold_) || !positive_finite(common_force_) ||
      !positive_finite(softness_) || !positive_finite(knee_)) {
    throw std::invalid_argument(
        "ForceMap: force_threshold, common_force and softness must be finite and > 0");
  }
}

bool ForceMap::set_common_force(double common_force) noexcept {
  const double knee = softness_ * common_force;
  if (!positive_finite(common_force) || !positive_finite(knee)) return false;
  common_force_ = common_force;
  knee_ = knee;
  return true;
}

double ForceMap::magnitude(double force_norm) const noexcept {
  // Corrected Eq. 1: (2T/pi) atan(|F|/(k c)). No "- pi" shift, so 0 maps to 0 and the curve is
  // increasing on [0, inf). !(x > 0) also catches NaN. An overflowing quotient gives atan = pi/2.
  if (!(force_norm > 0.0)) return 0.0;
  const double m = (2.0 * force_threshold_ / kPi) * std::atan(force_norm / knee_);
  return std::min(m, force_threshold_);  // (2T/pi)*fl(pi/2) may round one ulp above T
}

double ForceMap::slope(double force_norm) const noexcept {
  if (!(force_norm > 0.0)) return slope_at_zero();
  const double x = force_norm / knee_;
  return slope_at_zero() / (1.0 + x * x);
}

double ForceMap::slope_at_zero() const noexcept { return 2.0 * force_threshold_ / (kPi * knee_); }

Eigen::Vector3d ForceMap::apply(const Eigen::Vector3d& f) const noexcept {
  // NaN anywhere: no trustworthy direction or size. Output zero rather than propagate NaN to the
  // device (Eq. 1 as printed would send NaN).
  if (f.hasNaN()) return Eigen::Vector3d::Zero();
  const double largest = f.cwiseAbs().maxCoeff();
  if (largest == 0.0) return Eigen::Vector3d::Zero();
  if (std::isinf(largest)) {
    // Limit direction of a force growing without bound along its infinite axes; fully saturated.
    Eigen::Vector3d dir;
    for (int a = 0; a < 3; ++a) dir[a] = std::isinf(f[a]) ? std::copysign(1.0, f[a]) : 0.0;
    return dir.normalized() * force_threshold_;
  }
  // One gain for the whole vector (not per axis, which would rotate the force). Normalising by
  // the largest component first keeps the norm free of overflow (1e200) and underflow (1e-200):
  // |unit| is in [1, sqrt(3)].
  const Eigen::Vector3d unit = f / largest;
  const double unit_norm = unit.norm();
  const double norm = largest * unit_norm;  // may overflow to inf: magnitude() saturates to T
  return unit * (magnitude(norm) / unit_norm);
}

}  // namespace hvss::haptics
