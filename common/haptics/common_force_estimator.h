#pragma once
// Online estimate of Eq. 1's commonForce, "the force that appears with a high frequency": the mode
// of the distribution of |F| during contact. The paper gives no value and no method; a fixed
// constant is wrong as soon as the tissue, tool or force method (penalty / deformable model /
// insert spring, whose magnitudes differ by orders) changes, so ForceMap can take this estimate.
// A log-spaced histogram with exponential forgetting, and a held mode (see the estimator).

#include <array>

#include <Eigen/Core>

namespace hvss::haptics {

struct CommonForceEstimatorConfig {
  double min_force = 1e-2;        // [N] below: not in contact, sample ignored
  double max_force = 1e5;         // [N] top of the histogram (7 decades with min_force)
  double time_constant = 2.0;     // tau [s]: forgetting time, "the last tau seconds of contact"
  double min_contact_time = 0.1;  // [s] of (decayed) contact before the estimate is used
  double fallback = 1.0;          // [N] estimate before that (and after reset())
  double mode_hysteresis = 1.0;   // h >= 1: the held mode bin changes when outweighed h times
};

// Method: a histogram of |F| over LOG-spaced bins (forces span decades; a relative resolution is
// what matters for a softness parameter), with exponential forgetting: each contact sample adds
// weight dt to its bin after all bins are multiplied by exp(-dt/tau). The histogram therefore
// holds the last ~tau seconds OF CONTACT (time out of contact does not age it, so the estimate
// survives between touches). The mode is the heaviest bin, refined by a parabola through it and
// its neighbours (sub-bin accuracy), reported at the geometric bin position.
// Samples below min_force count as "not in contact" and are ignored (the zeros between touches
// would otherwise be the mode); samples above max_force go to the top bin; non-finite samples and
// dt <= 0 are ignored. Until the histogram holds min_contact_time seconds of contact the estimate
// is the fallback value.
//
// Hysteresis (mode_hysteresis = h >= 1): the reported mode is a HELD bin, which changes to the
// heaviest bin only once that bin outweighs the held one by the factor h. With h = 1 this is the
// plain mode. Why: a contact's |F| distribution is often two-humped (a press and a stroke), and
// when the humps weigh about the same the plain mode hops between them on small perturbations
// (docs/LATENCY.md: 0.81 N -> 0.47 N at 3.65 s of a 50-ms run while the 0-ms run stays at
// 0.62 N); the map's gain is 1/c, so each hop is a gain step. A stationary distribution still
// converges to its mode: any bin heavier than h times the held one takes over, so the held bin
// is always within the factor h of the heaviest (and is the heaviest when it is unique by h).
//
// Per tick: add() is O(kBins) multiply-adds, noexcept, no allocation (fixed std::array), no
// locks; the object is a plain copyable value.
class CommonForceEstimator {
 public:
  static constexpr int kBins = 64;  // 7 decades / 64 bins: 29% per bin, parabola refines

  CommonForceEstimator() : CommonForceEstimator(CommonForceEstimatorConfig{}) {}
  // Throws std::invalid_argument on a nonsensical config (setup time).
  explicit CommonForceEstimator(const CommonForceEstimatorConfig& config);

  void add(double force_norm, double dt) noexcept;
  void add(const Eigen::Vector3d& force, double dt) noexcept { add(force.norm(), dt); }

  // Mode of |F| over the recent contact, or the fallback. O(kBins).
  double common_force() const noexcept;
  // Decayed contact time the histogram holds [s] (at most about tau).
  double contact_time() const noexcept { return total_; }
  // The held mode bin (-1: no contact sample yet).
  int mode_bin() const noexcept { return held_; }
  void reset() noexcept;

 private:
  int bin_of(double force_norm) const noexcept;

  CommonForceEstimatorConfig config_;
  double log_min_;
  double bins_per_log_;  // kBins / (log max - log min)
  std::array<double, kBins> weight_{};
  double total_ = 0.0;
  int held_ = -1;  // the reported mode bin (hysteresis); -1: none yet
};

}  // namespace hvss::haptics
