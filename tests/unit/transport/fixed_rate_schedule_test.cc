// server/network/fixed_rate_schedule.h with a fake clock: the rate logic of the networked server,
// tested deterministically instead of by measuring a real run's rate.
#include <gtest/gtest.h>

#include "server/network/fixed_rate_schedule.h"

#include <cstdint>

namespace hvss::network {
namespace {

constexpr int64_t kStart = 1'000'000'000, kPeriod = 2'000'000;  // 500 Hz

TEST(FixedRateSchedule, OnTimeStepsFollowTheGrid) {
  FixedRateSchedule s(kStart, kPeriod);
  for (int64_t i = 1; i <= 1000; ++i) {
    ASSERT_EQ(s.deadline(), kStart + i * kPeriod);
    // Steps of varying length, all shorter than a period: no drift, whatever they take.
    const int64_t end = s.deadline() + (i % 7) * 250'000;
    EXPECT_FALSE(s.finish_step(end));
  }
  EXPECT_EQ(s.steps(), 1000u);
  EXPECT_EQ(s.skipped(), 0u);
  EXPECT_EQ(s.overruns(), 0u);
  EXPECT_EQ(s.deadline(), kStart + 1001 * kPeriod);
}

TEST(FixedRateSchedule, StepEndingExactlyOnTheNextDeadlineIsNotAnOverrun) {
  FixedRateSchedule s(kStart, kPeriod);
  EXPECT_FALSE(s.finish_step(kStart + 2 * kPeriod));
  EXPECT_EQ(s.deadline(), kStart + 2 * kPeriod);
}

TEST(FixedRateSchedule, OverrunRunsTheNextStepAtOnceAndSkipsWholeMissedPeriods) {
  FixedRateSchedule s(kStart, kPeriod);
  // The first step (deadline start + P) takes 3.5 periods: it ends at start + 4.5 P. Deadlines
  // 2P and 3P passed with no step (skipped); 4P is in progress, so the next step runs at once.
  const int64_t end = kStart + kPeriod + 3 * kPeriod + kPeriod / 2;
  EXPECT_TRUE(s.finish_step(end));
  EXPECT_EQ(s.deadline(), kStart + 4 * kPeriod);
  EXPECT_LE(s.deadline(), end);  // due now
  EXPECT_EQ(s.skipped(), 2u);
  EXPECT_EQ(s.overruns(), 1u);
  // That step is short: back on the grid, phase kept, no catch-up burst.
  EXPECT_FALSE(s.finish_step(end + 100'000));
  EXPECT_EQ(s.deadline(), kStart + 5 * kPeriod);
  EXPECT_EQ(s.steps(), 2u);
  EXPECT_EQ(s.periods(), 4u);
}

TEST(FixedRateSchedule, LongStallGivesOneStepNotABurst) {
  FixedRateSchedule s(kStart, kPeriod);
  s.finish_step(kStart + kPeriod + 1'000 * kPeriod + 1);  // a 1000-period stall
  int64_t now = kStart + kPeriod + 1'000 * kPeriod + 1;
  int immediate = 0;
  // Fast steps from here on: count how many start at once (deadline already passed).
  for (int i = 0; i < 20; ++i) {
    if (s.deadline() <= now) ++immediate;
    now = std::max(now, s.deadline()) + 1000;
    s.finish_step(now);
  }
  EXPECT_EQ(immediate, 1);
}

TEST(FixedRateSchedule, PeriodsAccountForElapsedTimeAfterAnyStep) {
  // periods() == floor(elapsed / P) or one less after every step, on time or late: the invariant
  // the integration test checks on a real run.
  FixedRateSchedule s(kStart, kPeriod);
  int64_t now = kStart;
  const int64_t lengths[] = {100, 1'999'999, 2'000'000, 2'000'001, 7'300'000, 50, 13'999'999};
  for (int round = 0; round < 50; ++round) {
    for (int64_t len : lengths) {
      const int64_t begin = std::max(now, s.deadline());
      now = begin + len;
      s.finish_step(now);
      const auto floor_periods = static_cast<uint64_t>((now - kStart) / kPeriod);
      ASSERT_TRUE(s.periods() == floor_periods || s.periods() + 1 == floor_periods)
          << s.periods() << " vs " << floor_periods;
      ASSERT_EQ(s.periods(), s.steps() + s.skipped());
    }
  }
}

}  // namespace
}  // namespace hvss::network
