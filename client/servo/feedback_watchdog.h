#pragma once
// Feedback watchdog: when the newest server feedback is older than a bound (default 3
// server periods) the client's force is faded smoothly to zero; when feedback comes back (or
// arrives for the first time) the force ramps up again over the same time.

#include <cstdint>

namespace hvss::servo {

struct FeedbackWatchdogConfig {
  double server_period_s = 0.002;  // the server step (500 Hz in scenes/kidney_tumor.pbtxt)
  double timeout_periods = 3;      // feedback older than this many periods is stale
  double fade_s = 0.075;           // fade out / ramp up time, 0.05 .. 0.1 s
};

enum class WatchdogState {
  waiting,     // no feedback yet: scale 0
  ramping_up,  // fresh feedback, scale rising
  connected,   // fresh feedback, scale 1
  fading_out,  // stale feedback, scale falling
  lost,        // stale feedback, scale 0
};

const char* to_string(WatchdogState state) noexcept;

// Why a fade and not a cut or a hold:
//  * holding the last force (or the last local model's force at a moving position) while the
//    server is gone renders a world that may have changed -- the user pushes through tissue that
//    was cut, or is pushed by tissue that moved away;
//  * extrapolating the force over time is worse: it invents energy (a passive port would need to
//    know the future) -- so the watchdog NEVER extrapolates: it only multiplies the force the
//    client already computes by a scale in [0, 1];
//  * cutting at once is a force step, felt as a knock and, on a stiff contact, a release the hand
//    overshoots; 50-100 ms is slower than the hand's reflex loop but faster than a deliberate
//    move, so the user feels the contact "soften away" rather than a knock or a ghost wall.
//
// The fade is a smoothstep of a progress p in [0, 1] that moves at 1/fade_s towards 1 (fresh
// feedback) or 0 (stale): scale = p^2 (3 - 2p). It is C1: its slope is zero at both ends, so the
// force rate does not jump when a fade starts or ends (max slope 1.5/fade_s mid-way). Because p is
// a state that moves, not a timer that restarts, a reconnect in the middle of a fade turns the
// ramp around from where it is: no jump either way. The ramp is a function of time, not of
// ticks, so it does not depend on how often update() is called.
//
// Pure, no allocation, deterministic; time (integer ns on the servo clock) is passed in.
class FeedbackWatchdog {
 public:
  // Throws std::invalid_argument for non-finite or non-positive values, or fade_s outside
  // [0.05, 0.1] s (setup time).
  explicit FeedbackWatchdog(const FeedbackWatchdogConfig& config = {});

  // A new feedback packet arrived at arrival_ns (servo clock).
  void feedback(std::int64_t arrival_ns) noexcept;
  // Advances the fade to now_ns and returns the force scale in [0, 1]. A now earlier than the
  // previous update changes nothing.
  double update(std::int64_t now_ns) noexcept;
  // Back to waiting (scale 0, no feedback seen).
  void reset() noexcept;

  double scale() const noexcept { return scale_; }
  WatchdogState state() const noexcept { return state_; }
  bool has_feedback() const noexcept { return has_feedback_; }
  // Age of the newest feedback at the last update, s (-1: none yet).
  double age_s() const noexcept { return age_s_; }
  double timeout_s() const noexcept { return static_cast<double>(timeout_ns_) * 1e-9; }
  std::uint64_t timeouts() const noexcept { return timeouts_; }  // fresh -> stale transitions
  const FeedbackWatchdogConfig& config() const noexcept { return config_; }

 private:
  FeedbackWatchdogConfig config_;
  std::int64_t timeout_ns_;
  std::int64_t fade_ns_;
  bool has_feedback_ = false;
  bool fresh_ = false;
  bool updated_ = false;
  std::int64_t arrival_ns_ = 0;
  std::int64_t last_update_ns_ = 0;
  std::int64_t progress_ns_ = 0;  // 0 .. fade_ns_: integer, so a ramp ends exactly on time
  double scale_ = 0;
  double age_s_ = -1;
  WatchdogState state_ = WatchdogState::waiting;
  std::uint64_t timeouts_ = 0;
};

}  // namespace hvss::servo
