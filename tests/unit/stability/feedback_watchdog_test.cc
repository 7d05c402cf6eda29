// The feedback watchdog (client/servo/feedback_watchdog.h) on a virtual clock: no force before
// feedback, smoothstep ramp up over fade_s, hold while fresh, fade out after the bound, reversal
// without a jump on reconnect, independence of the update rate, bad config.
#include "client/servo/feedback_watchdog.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace {

using hvss::servo::FeedbackWatchdog;
using hvss::servo::FeedbackWatchdogConfig;
using hvss::servo::WatchdogState;

constexpr std::int64_t kMs = 1'000'000;
constexpr double kFade = 0.075;

double smoothstep(double p) {
  p = std::clamp(p, 0.0, 1.0);
  return p * p * (3 - 2 * p);
}

TEST(FeedbackWatchdog, NoFeedbackNoForce) {
  FeedbackWatchdog w;
  for (int k = 0; k < 500; ++k) EXPECT_EQ(w.update(k * kMs), 0.0);
  EXPECT_EQ(w.state(), WatchdogState::waiting);
  EXPECT_EQ(w.age_s(), -1.0);
  EXPECT_NEAR(w.timeout_s(), 0.006, 1e-15);  // 3 periods of the 500 Hz server
}

TEST(FeedbackWatchdog, RampsUpAlongASmoothstepOverTheFadeTime) {
  FeedbackWatchdog w;  // defaults: 2 ms server, 3 periods, 75 ms
  const std::int64_t t0 = 40 * kMs;
  double previous = 0, max_step = 0;
  for (std::int64_t t = t0; t <= t0 + 100 * kMs; t += kMs) {
    if ((t - t0) % (2 * kMs) == 0) w.feedback(t);  // a packet every server period
    const double s = w.update(t);
    EXPECT_NEAR(s, smoothstep(static_cast<double>(t - t0) * 1e-9 / kFade), 1e-12) << t;
    EXPECT_GE(s, previous);
    max_step = std::max(max_step, s - previous);
    previous = s;
    EXPECT_EQ(w.state(), t - t0 < 75 * kMs ? WatchdogState::ramping_up : WatchdogState::connected)
        << t;
  }
  EXPECT_EQ(previous, 1.0);
  // Steepest point of a smoothstep: 1.5 / fade per second.
  EXPECT_LE(max_step, 1.5 * 1e-3 / kFade + 1e-12);
  EXPECT_GT(max_step, 1.49 * 1e-3 / kFade);
}

TEST(FeedbackWatchdog, FadesOutOnlyAfterTheBoundAndReachesZeroAfterTheFadeTime) {
  FeedbackWatchdog w;
  std::int64_t t = 0;
  for (; t <= 200 * kMs; t += kMs) {
    if (t % (2 * kMs) == 0) w.feedback(t);
    w.update(t);
  }
  ASSERT_EQ(w.scale(), 1.0);
  const std::int64_t last = 200 * kMs;  // the last packet
  // Fresh up to and including age = bound (6 ms) ...
  EXPECT_EQ(w.update(last + 6 * kMs), 1.0);
  EXPECT_EQ(w.state(), WatchdogState::connected);
  EXPECT_EQ(w.timeouts(), 0u);
  // ... stale from then on: the fade starts at the bound.
  for (std::int64_t dt = 7 * kMs; dt <= 100 * kMs; dt += kMs) {
    const double s = w.update(last + dt);
    EXPECT_NEAR(s, smoothstep(1 - static_cast<double>(dt - 6 * kMs) * 1e-9 / kFade), 1e-12) << dt;
  }
  EXPECT_EQ(w.scale(), 0.0);
  EXPECT_EQ(w.state(), WatchdogState::lost);
  EXPECT_EQ(w.timeouts(), 1u);
  EXPECT_NEAR(w.age_s(), 0.100, 1e-12);
}

TEST(FeedbackWatchdog, BoundFollowsTheServerPeriodAndCount) {
  FeedbackWatchdog w({0.010, 2, 0.05});  // 100 Hz server, 2 periods: 20 ms
  w.feedback(0);
  w.update(0);
  EXPECT_NEAR(w.update(20 * kMs), smoothstep(0.4), 1e-12);  // fresh at 20 ms: still ramping
  EXPECT_EQ(w.state(), WatchdogState::ramping_up);
  w.update(20 * kMs + 1);
  EXPECT_EQ(w.state(), WatchdogState::fading_out);
}

TEST(FeedbackWatchdog, ReconnectMidFadeTurnsTheRampAroundWithoutAJump) {
  FeedbackWatchdog w;
  std::int64_t t = 0;
  for (; t <= 100 * kMs; t += kMs) {
    w.feedback(t);
    w.update(t);
  }
  // Lost at 100 ms: fading from 106 ms; reconnect at 130 ms.
  double previous = w.scale(), biggest_jump = 0, lowest = 1;
  for (; t <= 300 * kMs; t += kMs) {
    if (t >= 130 * kMs) w.feedback(t);
    const double s = w.update(t);
    biggest_jump = std::max(biggest_jump, std::abs(s - previous));
    lowest = std::min(lowest, s);
    previous = s;
  }
  EXPECT_LE(biggest_jump, 1.5 * 1e-3 / kFade + 1e-12);
  // Stale from 107 ms (age > 6 ms), fresh again at 130 ms: 23 ms of the 75 ms fade, so
  // p = 1 - 23/75 at the bottom.
  EXPECT_NEAR(lowest, smoothstep(1 - 23.0 / 75), 1e-12);
  EXPECT_EQ(previous, 1.0);
  EXPECT_EQ(w.timeouts(), 1u);
}

TEST(FeedbackWatchdog, TheRampIsAFunctionOfTimeNotOfUpdates) {
  FeedbackWatchdog fast, slow;
  fast.feedback(0);
  slow.feedback(0);
  for (std::int64_t t = 0; t <= 60 * kMs; t += kMs / 4) {
    fast.feedback(t);
    slow.feedback(t);
    fast.update(t);
    if (t % (3 * kMs) == 0) slow.update(t);
    if (t % (3 * kMs) == 0) {
      EXPECT_NEAR(fast.scale(), slow.scale(), 1e-12) << t;
    }
  }
  EXPECT_GT(fast.scale(), 0.5);
}

TEST(FeedbackWatchdog, AClockGoingBackwardsOrAFutureStampChangesNothingOdd) {
  FeedbackWatchdog w;
  for (std::int64_t t = 0; t <= 30 * kMs; t += kMs) {
    w.feedback(t);
    w.update(t);
  }
  const double s = w.scale();
  EXPECT_NEAR(s, smoothstep(30.0 / 75), 1e-12);
  EXPECT_EQ(w.update(10 * kMs), s);  // earlier now: ignored
  w.feedback(35 * kMs);              // stamped ahead of the servo clock: age 0, fresh
  w.update(31 * kMs);
  EXPECT_EQ(w.age_s(), 0.0);
  EXPECT_GT(w.scale(), s);
  w.feedback(1 * kMs);  // an older stamp than the one held is not news
  w.update(41 * kMs + 1);
  EXPECT_EQ(w.state(), WatchdogState::fading_out);
}

TEST(FeedbackWatchdog, ResetGoesBackToWaiting) {
  FeedbackWatchdog w;
  w.feedback(0);
  w.update(0);
  w.update(50 * kMs);
  w.reset();
  EXPECT_EQ(w.update(60 * kMs), 0.0);
  EXPECT_EQ(w.state(), WatchdogState::waiting);
}

TEST(FeedbackWatchdog, BadConfigIsRejected) {
  EXPECT_THROW(FeedbackWatchdog({0.002, 3, 0.03}), std::invalid_argument);  // fade < 50 ms
  EXPECT_THROW(FeedbackWatchdog({0.002, 3, 0.2}), std::invalid_argument);   // fade > 100 ms
  EXPECT_THROW(FeedbackWatchdog({0, 3, 0.075}), std::invalid_argument);
  EXPECT_THROW(FeedbackWatchdog({0.002, 0, 0.075}), std::invalid_argument);
  EXPECT_THROW(FeedbackWatchdog({NAN, 3, 0.075}), std::invalid_argument);
  EXPECT_NO_THROW(FeedbackWatchdog({0.002, 3, 0.05}));
  EXPECT_NO_THROW(FeedbackWatchdog({0.002, 3, 0.1}));
}

}  // namespace
