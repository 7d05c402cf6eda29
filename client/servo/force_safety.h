#pragma once
// The last stage before device.write(): whatever went wrong upstream, the device gets a finite
// force within its limits that does not jump. Rules, in this order:
//  1. Non-finite guard: any NaN/Inf component -> zero force AT ONCE, and the rate limiter restarts
//     from zero. Removing force cannot inject energy, and ramping down from a value we no longer
//     trust would keep pushing with it.
//  2. Magnitude clamp: |F| <= max_force (the device's peak, 7.9 N on a PHANToM Desktop), scaling
//     the vector so its direction is kept (clamping per axis would turn it).
//  3. Rate limit: |F_k - F_{k-1}| <= max_rate * period, as a vector (direction of the change kept).
//     Default 1 N/ms: the whole 7.9 N range in 8 ms, so a step from a bad packet or a model switch
//     arrives as a short ramp, while normal rendering never reaches it (a 1.5 N/mm wall hit at
//     0.5 m/s asks 0.75 N/ms). A limit far below that would act as a lag inside the stiff position
//     loop and cause limit cycles. Because both the previous output and the clamped input are
//     inside the ball |F| <= max_force, so is every point between them: rule 3 keeps rule 2.
// noexcept, no allocation; counters say how often each rule acted.

#include <Eigen/Core>

#include <cstdint>

namespace hvss::servo {

struct ForceSafetyConfig {
  double max_force = 7.9;  // N
  double max_rate = 1.0;   // N/ms
  double period = 1e-3;    // s, servo period
};

class ForceSafety {
 public:
  // Throws std::invalid_argument unless every value is finite and > 0 (setup time).
  explicit ForceSafety(const ForceSafetyConfig& config);

  Eigen::Vector3d apply(const Eigen::Vector3d& force) noexcept;
  // A fault upstream: output zero now (same as a non-finite input).
  Eigen::Vector3d fault() noexcept;

  const Eigen::Vector3d& last() const noexcept { return last_; }
  double max_step() const noexcept { return max_step_; }  // N per tick
  const ForceSafetyConfig& config() const noexcept { return config_; }
  std::uint64_t non_finite_count() const noexcept { return non_finite_; }
  std::uint64_t clamp_count() const noexcept { return clamped_; }
  std::uint64_t rate_limit_count() const noexcept { return rate_limited_; }

 private:
  ForceSafetyConfig config_;
  double max_step_;
  Eigen::Vector3d last_ = Eigen::Vector3d::Zero();
  std::uint64_t non_finite_ = 0, clamped_ = 0, rate_limited_ = 0;
};

}  // namespace hvss::servo
