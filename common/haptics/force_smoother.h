#pragma once
// The SMOOTH step of the force-feedback post-processing (paper Algorithm II, Fig. 4): a linear
// interpolation from the force the device is producing to each new response force.
//
// Algorithm II as printed:
//   if responseForce != GetForceFromCR() then
//     responseForce <- GetForceFromCR(); step <- 0
//     stepForce <- (responseForce - feedbackForce) / stepAmount
//   end if
//   while step < stepAmount do feedbackForce += stepForce; step++ end while
//   setPhantomForce(feedbackForce)
// The while loop runs all stepAmount increments inside ONE call, so the force sent to the device
// jumps straight to the new response: no smoothing in time at all (docs/PAPER.md;
// printed_algorithm_ii() reproduces it). The text says the interpolation should span 50-100 ms,
// i.e. the intent is ONE increment per haptic tick. ForceSmoother does that (see the class).

#include <Eigen/Core>

namespace hvss::haptics {

// Algorithm II with one increment per servo tick:
//  * submit(response): if it differs from the last response, restart the ramp FROM THE CURRENT
//    OUTPUT (not from the previous target): stepForce = (response - output) / stepAmount;
//  * tick(): one increment per servo tick while step < stepAmount; the last increment lands
//    exactly on the target (no rounding drift). Between restarts the output changes by at most
//    |response - output at restart| / stepAmount per tick, so it is continuous however often or
//    irregularly responses arrive (a 500 Hz server: every 2 ticks).
//
// Default stepAmount = 64 ticks = 64 ms at 1 kHz, inside the paper's 50-100 ms and towards the
// low end on purpose: when responses arrive faster than stepAmount ticks (500 Hz server) every
// restart covers a fraction 1/stepAmount of the remaining gap per tick, so the smoother acts as a
// first-order lag with time constant ~stepAmount ticks (63% after 64 ms, 95% after ~190 ms).
// Longer feels "stagnant", the paper's own warning; much shorter leaves the server's 2 ms
// staircase and solver noise in the force. 64 ms also covers several lost 500 Hz packets.
//
// Per tick: submit() and tick() are noexcept, allocation- and lock-free; plain value type.
class ForceSmoother {
 public:
  static constexpr int kDefaultStepAmount = 64;

  // Throws std::invalid_argument if step_amount < 1 (setup time).
  explicit ForceSmoother(int step_amount = kDefaultStepAmount,
                         const Eigen::Vector3d& initial = Eigen::Vector3d::Zero());

  // A response force arrived (already mapped). Same value as the last one: ignored, the ramp goes
  // on (Algorithm II's "if responseForce != GetForceFromCR()"). Non-finite: ignored, so a bad
  // packet cannot put NaN on the device. Returns true if the ramp restarted.
  bool submit(const Eigen::Vector3d& response) noexcept;

  // One haptic tick: at most one increment. Returns the force to send to the device.
  const Eigen::Vector3d& tick() noexcept;

  const Eigen::Vector3d& output() const noexcept { return output_; }
  const Eigen::Vector3d& target() const noexcept { return target_; }
  const Eigen::Vector3d& step_force() const noexcept { return step_force_; }
  int step_amount() const noexcept { return step_amount_; }
  // Ticks left before the output reaches target(); 0 when settled.
  int remaining_steps() const noexcept { return step_amount_ - step_; }

  // Jump to a force with no ramp (e.g. after the device was re-homed or the contact ended).
  void reset(const Eigen::Vector3d& force = Eigen::Vector3d::Zero()) noexcept;

 private:
  int step_amount_;
  int step_;  // increments done since the last restart; == step_amount_ when settled
  Eigen::Vector3d output_;
  Eigen::Vector3d target_;
  Eigen::Vector3d step_force_;
};

// State of printed_algorithm_ii(): the pseudo-code's variables.
struct PrintedAlgorithmIIState {
  Eigen::Vector3d response_force = Eigen::Vector3d::Zero();
  Eigen::Vector3d feedback_force = Eigen::Vector3d::Zero();
  Eigen::Vector3d step_force = Eigen::Vector3d::Zero();
  int step = 0;
};

// Algorithm II exactly as printed, one call per haptic tick; force_from_cr = GetForceFromCR().
// Returns the force passed to setPhantomForce. Only for comparison and tests.
Eigen::Vector3d printed_algorithm_ii(PrintedAlgorithmIIState& state,
                                     const Eigen::Vector3d& force_from_cr,
                                     int step_amount) noexcept;

}  // namespace hvss::haptics
