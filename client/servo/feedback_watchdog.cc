#include "client/servo/feedback_watchdog.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hvss::servo {
namespace {

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("FeedbackWatchdogConfig: ") + what);
}

const FeedbackWatchdogConfig& checked(const FeedbackWatchdogConfig& c) {
  require(std::isfinite(c.server_period_s) && c.server_period_s > 0,
          "server_period_s must be finite and > 0");
  require(std::isfinite(c.timeout_periods) && c.timeout_periods > 0,
          "timeout_periods must be finite and > 0");
  require(c.server_period_s * c.timeout_periods < 10, "the timeout must be below 10 s");
  // 50-100 ms (feedback_watchdog.h): shorter is felt as a knock; longer keeps rendering a world
  // that is gone.
  require(std::isfinite(c.fade_s) && c.fade_s >= 0.05 - 1e-12 && c.fade_s <= 0.1 + 1e-12,
          "fade_s must be in [0.05, 0.1] s");
  return c;
}

}  // namespace

const char* to_string(WatchdogState state) noexcept {
  switch (state) {
    case WatchdogState::waiting:
      return "waiting";
    case WatchdogState::ramping_up:
      return "ramping_up";
    case WatchdogState::connected:
      return "connected";
    case WatchdogState::fading_out:
      return "fading_out";
    case WatchdogState::lost:
      return "lost";
  }
  return "?";
}

FeedbackWatchdog::FeedbackWatchdog(const FeedbackWatchdogConfig& config)
    : config_(checked(config)),
      timeout_ns_(std::llround(config.server_period_s * config.timeout_periods * 1e9)),
      fade_ns_(std::llround(config.fade_s * 1e9)) {}

void FeedbackWatchdog::feedback(std::int64_t arrival_ns) noexcept {
  // The newest packet wins; a stamp older than the one held is not news.
  if (!has_feedback_ || arrival_ns > arrival_ns_) arrival_ns_ = arrival_ns;
  has_feedback_ = true;
}

double FeedbackWatchdog::update(std::int64_t now_ns) noexcept {
  if (updated_ && now_ns < last_update_ns_) return scale_;
  const std::int64_t dt = updated_ ? now_ns - last_update_ns_ : 0;
  updated_ = true;
  last_update_ns_ = now_ns;

  const bool was_fresh = fresh_;
  // A stamp ahead of now (another clock) counts as age 0, not as negative age.
  const std::int64_t age = has_feedback_ ? std::max<std::int64_t>(0, now_ns - arrival_ns_) : 0;
  age_s_ = has_feedback_ ? static_cast<double>(age) * 1e-9 : -1.0;
  fresh_ = has_feedback_ && age <= timeout_ns_;
  if (was_fresh && !fresh_) ++timeouts_;

  progress_ns_ =
      fresh_ ? std::min(fade_ns_, progress_ns_ + dt) : std::max<std::int64_t>(0, progress_ns_ - dt);
  const double p = static_cast<double>(progress_ns_) / static_cast<double>(fade_ns_);
  scale_ = p * p * (3.0 - 2.0 * p);  // smoothstep: C1 at both ends

  if (!has_feedback_)
    state_ = WatchdogState::waiting;
  else if (fresh_)
    state_ = progress_ns_ == fade_ns_ ? WatchdogState::connected : WatchdogState::ramping_up;
  else
    state_ = progress_ns_ == 0 ? WatchdogState::lost : WatchdogState::fading_out;
  return scale_;
}

void FeedbackWatchdog::reset() noexcept {
  has_feedback_ = fresh_ = updated_ = false;
  arrival_ns_ = last_update_ns_ = 0;
  progress_ns_ = 0;
  scale_ = 0;
  age_s_ = -1;
  state_ = WatchdogState::waiting;
}

}  // namespace hvss::servo
