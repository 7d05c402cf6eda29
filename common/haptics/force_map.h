#pragma once
// The MAP step of the force-feedback post-processing (paper Eq. 1): response forces from the
// server are far outside the device range (PHANToM Desktop: 0-7.9 N), so they are compressed into
// [0, forceThreshold] (paper: 2 N) before the smooth step (force_smoother.h).
//
// Eq. 1, per axis a in {x, y, z}:
//   scaled_a = 2 * f_a * atan((forceMax - pi) / (4 * commonForce)) * forceThreshold
//              / (pi * forceMax)
// forceMax = max_a |f_a|, commonForce = the force that appears most often
// (common_force_estimator.h), forceThreshold = the largest force sent to the device.
//
// Every axis shares the factor 2*atan(...)*T/(pi*forceMax), so Eq. 1 is a uniform scaling of the
// vector and its largest component becomes (2T/pi)*atan((forceMax - pi)/(4c)): an arctan
// saturation towards T, with commonForce setting the softness. That is the intent. As printed it
// is defective (docs/PAPER.md; PrintedForceMap reproduces it and the tests show it):
//  * forceMax < pi: the atan argument is negative, the factor is negative and the force the user
//    feels points the opposite way (pushes the tool INTO the tissue);
//  * forceMax = pi: zero output (a 3.14 N response is felt as nothing, whatever the units);
//  * forceMax = 0: 0/0 = NaN sent to the device;
//  * |output| is not monotone in |f|: it falls from (2T/pi)*atan(pi/(4c)) at f -> 0+ down to 0 at
//    pi, then rises; it also jumps at 0 (the limit f -> 0+ is not 0);
//  * forceMax is the infinity norm, so the bound T holds per component, not for the vector: a
//    diagonal force maps to up to sqrt(3)*T, and the map depends on the orientation of the axes.
//
// ForceMap is the corrected map used by default (formula and reasons above ForceMap).
//
// Per-tick use: apply() is noexcept, allocation-free and branch-light (value types only).

#include <Eigen/Core>

namespace hvss::haptics {

// Eq. 1 exactly as printed (defects included). Only for comparison and tests; never feed the
// device with it.
class PrintedForceMap {
 public:
  PrintedForceMap(double force_threshold, double common_force) noexcept
      : force_threshold_(force_threshold), common_force_(common_force) {}
  // Literal Eq. 1, per axis, same operation order as printed. NaN at f = 0; reversed for
  // forceMax < pi.
  Eigen::Vector3d apply(const Eigen::Vector3d& f) const noexcept;

 private:
  double force_threshold_;
  double common_force_;
};

struct ForceMapConfig {
  double force_threshold = 2.0;  // T [N]: the paper maps to 0~2 N (device max 7.9 N)
  double common_force = 1.0;     // c [N]: the force that appears most often; see estimator
  double softness = 4.0;         // k: |F| = k*c maps to T/2 (Eq. 1 uses k = 4)
};

// ForceMap is the corrected map used by default. It keeps Eq. 1's arctan shape and softness but
// drops the "- pi" shift and replaces the infinity norm by the Euclidean norm:
//   |F_out| = (2T/pi) * atan(|F| / (k*c)),   F_out = |F_out| * F/|F|,   F_out(0) = 0,
// with k = 4 (Eq. 1's constant; configurable). Equivalently |F_out| = T*(2/pi)*atan(pi|F|/(2Ts))
// with softness s = pi*k*c/(2T), the inverse of the slope at zero.
// Properties: continuous (Lipschitz with constant slope_at_zero()), strictly increasing in |F|,
// direction preserved, < T for every finite input, |F| = k*c maps to T/2, |F| = c maps to
// (2/pi)*atan(1/k)*T (0.156*T for k = 4), slope at zero 2T/(pi*k*c) (finite). For an axis-aligned
// force of size M it differs from Eq. 1 by (2T/pi)*(atan(M/(kc)) - atan((M-pi)/(kc))), at most
// T/(2c) and falling like 1/M^2: for the large forces the paper maps the two agree.
//
// Why the vector is scaled as a whole: applying the saturating curve to each axis independently
// (scaled_a = g(|f_a|) * sign(f_a)) compresses the large component much more than the small ones,
// so the output turns towards the diagonal (T = 2 N, c = 1 N: (100, 10, 0) N -> (0.97T, 0.76T, 0),
// from 5.7 deg to 38 deg off the x axis). A force that changes direction feels like a different
// contact; so the corrected map computes one gain from |F| and multiplies the whole vector by it.
class ForceMap {
 public:
  ForceMap() noexcept : ForceMap(ForceMapConfig{}) {}
  // Throws std::invalid_argument if T, c or k is not finite and > 0 (setup time, not per tick).
  explicit ForceMap(const ForceMapConfig& config);

  // Per tick. NaN in any component -> zero (a NaN force is a failed solve: the safe output is no
  // force; never NaN out). +-Inf components -> saturation T along the infinite axes (the limit
  // direction). Huge finite forces do not overflow (the norm is taken after scaling by max|f_a|).
  Eigen::Vector3d apply(const Eigen::Vector3d& f) const noexcept;

  // |F_out| as a function of |F| (>= 0); and its derivative d|F_out|/d|F|.
  double magnitude(double force_norm) const noexcept;
  double slope(double force_norm) const noexcept;
  // 2T/(pi*k*c): the largest slope and the map's Lipschitz constant.
  double slope_at_zero() const noexcept;

  // For an online estimate (CommonForceEstimator::common_force()). Ignores values that are not
  // finite and > 0 and returns false, so a bad estimate cannot break the map. noexcept, per tick.
  bool set_common_force(double common_force) noexcept;

  double force_threshold() const noexcept { return force_threshold_; }
  double common_force() const noexcept { return common_force_; }
  double softness() const noexcept { return softness_; }

 private:
  double force_threshold_;
  double common_force_;
  double softness_;
  double knee_;  // k*c: the atan argument is |F|/knee_
};

}  // namespace hvss::haptics
