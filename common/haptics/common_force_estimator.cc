#include "common/haptics/common_force_estimator.h"

#include <cmath>
#include <stdexcept>

namespace hvss::haptics {

CommonForceEstimator::CommonForceEstimator(const CommonForceEstimatorConfig& config)
    : config_(config) {
  const auto ok = [](double x) { return std::isfinite(x) && x > 0.0; };
  if (!ok(config.min_force) || !ok(config.max_force) || config.max_force <= config.min_force ||
      !ok(config.time_constant) || !std::isfinite(config.min_contact_time) ||
      config.min_contact_time < 0.0 || !ok(config.fallback) ||
      !std::isfinite(config.mode_hysteresis) || config.mode_hysteresis < 1.0) {
    throw std::invalid_argument("CommonForceEstimator: invalid configuration");
  }
  log_min_ = std::log(config.min_force);
  bins_per_log_ = kBins / (std::log(config.max_force) - log_min_);
}

int CommonForceEstimator::bin_of(double force_norm) const noexcept {
  const double b = (std::log(force_norm) - log_min_) * bins_per_log_;
  if (!(b < kBins)) return kBins - 1;  // above max_force (or inf): top bin
  return b < 0.0 ? 0 : static_cast<int>(b);
}

void CommonForceEstimator::add(double force_norm, double dt) noexcept {
  if (!std::isfinite(dt) || dt <= 0.0) return;
  if (std::isnan(force_norm) || force_norm < config_.min_force) return;  // not in contact
  // Exponential forgetting in contact time: the weights form an EWMA histogram.
  const double decay = std::exp(-dt / config_.time_constant);
  for (double& w : weight_) {
    w *= decay;
    if (w < 1e-200) w = 0.0;  // keep long contacts out of subnormal (slow) arithmetic
  }
  weight_[bin_of(force_norm)] += dt;
  total_ = total_ * decay + dt;
  int peak = 0;
  for (int i = 1; i < kBins; ++i) {
    if (weight_[i] > weight_[peak]) peak = i;  // ties: the lower (softer) force
  }
  if (held_ < 0 || weight_[peak] > config_.mode_hysteresis * weight_[held_]) held_ = peak;
}

double CommonForceEstimator::common_force() const noexcept {
  if (total_ < config_.min_contact_time || total_ <= 0.0) return config_.fallback;
  const int peak = held_;  // total_ > 0: at least one sample, so held_ >= 0
  // Parabolic refinement through (peak-1, peak, peak+1); a missing neighbour counts as empty.
  const double left = peak > 0 ? weight_[peak - 1] : 0.0;
  const double right = peak + 1 < kBins ? weight_[peak + 1] : 0.0;
  const double centre = weight_[peak];
  const double curvature = left - 2.0 * centre + right;
  double offset = 0.0;
  if (curvature < 0.0) offset = 0.5 * (left - right) / curvature;
  if (offset > 0.5) offset = 0.5;
  if (offset < -0.5) offset = -0.5;
  const double position = peak + 0.5 + offset;  // in bins, from min_force
  return std::exp(log_min_ + position / bins_per_log_);
}

void CommonForceEstimator::reset() noexcept {
  weight_.fill(0.0);
  total_ = 0.0;
  held_ = -1;
}

}  // namespace hvss::haptics
