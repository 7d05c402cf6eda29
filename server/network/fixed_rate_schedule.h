#pragma once
// The server's fixed-rate step schedule, kept free of clocks and sleeping so its logic can be
// tested deterministically with a fake clock (tests/unit/transport/fixed_rate_schedule_test.cc):
// the networked server asks deadline(), sleeps until it (clock_nanosleep TIMER_ABSTIME), steps,
// and reports the step's end time to finish_step().
//
// Deadlines lie on the grid start + i * period (i = 1, 2, ...), so the rate does not drift with
// the step time. Every grid period is accounted for exactly once: either a step started at or
// after its deadline, or it was skipped because a step overran past it. An overrun runs the next
// step at once (its deadline already passed) but skips the whole periods missed before it, so a
// slow step never causes a burst of catch-up steps (a burst would feed the tissue a row of poses
// squeezed into no time) and the phase of the grid is kept.
//
// Invariants the integration test checks on a real run (no wall-clock thresholds needed):
//   periods() = steps() + skipped() = index of the last step's deadline;
//   after a step ending at time e: periods() == floor((e - start) / period) or one less.

#include <cstdint>

namespace hvss::network {

class FixedRateSchedule {
 public:
  FixedRateSchedule(int64_t start_ns, int64_t period_ns)
      : start_ns_(start_ns), period_ns_(period_ns), deadline_ns_(start_ns + period_ns) {}

  // When the next step may start.
  int64_t deadline() const { return deadline_ns_; }

  // A step (started at or after deadline()) ended at end_ns: moves to the next deadline. Returns
  // true when the step overran the next deadline (the next step then starts at once).
  bool finish_step(int64_t end_ns) {
    ++steps_;
    deadline_ns_ += period_ns_;
    if (end_ns <= deadline_ns_) return false;
    // Skip the whole periods that ended during the step; the one in progress is run at once.
    const int64_t missed = (end_ns - deadline_ns_) / period_ns_;
    deadline_ns_ += missed * period_ns_;
    skipped_ += static_cast<uint64_t>(missed);
    ++overruns_;
    return true;
  }

  uint64_t steps() const { return steps_; }
  uint64_t skipped() const { return skipped_; }    // grid periods with no step
  uint64_t overruns() const { return overruns_; }  // steps that ended past the next deadline
  uint64_t periods() const { return steps_ + skipped_; }
  int64_t period_ns() const { return period_ns_; }
  int64_t start_ns() const { return start_ns_; }

 private:
  int64_t start_ns_;
  int64_t period_ns_;
  int64_t deadline_ns_;
  uint64_t steps_ = 0, skipped_ = 0, overruns_ = 0;
};

}  // namespace hvss::network
