#pragma once
// The client's 1 kHz servo tick (docs/ARCHITECTURE.md):
//   device.read() -> publish ToolCommand (CommandSink) -> take the latest Feedback (TripleBuffer,
//   filled by the network thread) -> local contact model at the CURRENT position -> map (Eq. 1,
//   haptics::ForceMap, commonForce from haptics::CommonForceEstimator) -> smooth (Algorithm II,
//   haptics::ForceSmoother) -> watchdog scale (feedback_watchdog.h) -> passivity controller
//   (passivity_controller.h) -> safety (force_safety.h) -> device.write().
//
// tick() is noexcept and does not allocate, lock, log or make system calls other than the
// device's own; everything it needs is built in the constructor. run() adds the timing loop.

#include "client/device/haptic_device.h"
#include "client/render/local_contact_model.h"
#include "client/servo/feedback_watchdog.h"
#include "client/servo/force_safety.h"
#include "client/servo/passivity_controller.h"
#include "client/servo/servo_messages.h"
#include "common/concurrency/spsc_ring.h"
#include "common/concurrency/triple_buffer.h"
#include "common/haptics/common_force_estimator.h"
#include "common/haptics/force_map.h"
#include "common/haptics/force_smoother.h"
#include "common/haptics/force_variance.h"

#include <array>
#include <atomic>
#include <cstdint>

namespace hvss::servo {

struct ServoConfig {
  double rate_hz = 1000.0;
  bool use_local_model = true;
  int model_fade_ticks = render::ContactModelBlender::kDefaultFadeTicks;
  bool map_enabled = true;  // false: forces go to the device unscaled (already in device range)
  haptics::ForceMapConfig map;
  bool adaptive_common_force = true;
  // Mode hysteresis 1.5 (common_force_estimator.h): the held mode changes only when another bin
  // outweighs it by half again. Without it the mode hopped between a press's and a stroke's hump
  // (0.81 N -> 0.47 N in a 50-ms run): a 1.7x gain step the follower below only smooths.
  haptics::CommonForceEstimatorConfig common_force{.mode_hysteresis = 1.5};
  // The map follows the estimate through a first-order lag in log c with this time constant
  // (s; 0: at once). The estimate jumps (fallback -> first estimate, mode hopping between
  // histogram bins) and the map's gain is 1/c: on the local-model path, which has no smoother, a
  // jump of c is a force step of the same ratio on the device (docs/LATENCY.md).
  double common_force_follow_s = 0.05;
  // Local model path: the model's stiffness is scaled so that the map's slope times it stays
  // within the device's max_stiffness (client/render/stiffness_limit.h).
  bool limit_rendered_stiffness = true;
  int smooth_steps = haptics::ForceSmoother::kDefaultStepAmount;
  double max_force_rate = 1.0;  // N/ms (force_safety.h); max force comes from device.limits()
  bool watchdog_enabled = false;
  FeedbackWatchdogConfig watchdog;
  bool passivity_enabled = false;
  PassivityConfig passivity;  // period_s and max_force are replaced by rate_hz and the device's
};

// One row of the servo trace (trace_writer.h writes them as CSV).
struct TraceRow {
  double time = 0;                   // device time, s
  std::array<double, 3> position{};  // m
  std::uint64_t command_seq = 0;
  std::uint64_t feedback_seq = 0;    // 0: none yet
  double feedback_age_ms = -1;       // servo clock now - receive time; -1: none yet
  std::array<double, 3> response{};  // N, unmapped: local model at x + response-force path
  std::array<double, 3> mapped{};    // N, after map, before smooth
  std::array<double, 3> device{};    // N, written to the device (after smooth and safety)
  double model_age_ms = -1;          // now - device time of the command the feedback used; -1: none
  double watchdog_scale = 1;         // force scale of the watchdog (1 when it is off)
  double energy_j = 0;               // passivity observer energy E (0 when the guard is off)
  double damping_ns_m = 0;           // passivity controller damping this tick, N s/m
};

// Two paths through map and smooth, chosen per feedback packet:
//  * LOCAL MODEL (use_local_model and the packet's model is valid): the model is cross-faded in
//    (render::ContactModelBlender, model_fade_ticks), evaluated at the current device position
//    every tick and mapped. It is NOT passed through the smoother: the smoother is a ramp of
//    stepAmount (64) ticks and acts as a 64 ms lag, and a lag inside the stiff position loop of a
//    wall makes it oscillate. Jumps between models are removed by the cross-fade instead. The
//    map multiplies the model's stiffness by up to its slope at zero, so each model's stiffness
//    is first scaled to keep that product within the device's (client/render/stiffness_limit.h),
//    and the map's commonForce follows its estimate through a lag (common_force_follow_s) so the
//    map's gain never steps.
//  * RESPONSE FORCE (no valid model, or use_local_model off = the paper's pipeline): the packet's
//    response force is mapped and submitted to the ForceSmoother ONLY when a NEW feedback seq
//    arrives; the smoother ticks every servo tick (Algorithm II as intended: one increment per
//    tick, docs/PAPER.md).
// The device force is the sum of the two (in steady state one of them is zero; while switching,
// one fades out as the other ramps in, so there is no jump either way), then safety.
// A feedback packet with any non-finite number is a server fault: both paths drop to zero at once
// and the device gets zero force on that tick (counted in rejected_feedback()).
//
// Watchdog and passivity guard are off by default: a ServoConfig{} loop renders the latest packet
// indefinitely (tests feed one packet for seconds of ticks). Turn them on for networked runs. The
// watchdog is fed the servo time at which each new feedback seq is first seen by the tick (within
// one tick of its receive stamp, and on the tick's own clock whatever clock the network thread
// stamped with). The passivity controller gets the device velocity and the device's max force, and
// is told the force safety actually let through (its rate limit). While the watchdog's scale is
// exactly 0 (server lost) the passivity controller is not run and its energy is reset: the device
// gets exactly zero force, and a reconnect starts fresh books.
//
// The commonForce estimate is fed with the unmapped response magnitude every tick (time in
// contact), and the map follows it when adaptive_common_force is on.
class ServoLoop {
 public:
  // `device` and `sink` (may be null: no network) must outlive the loop. Throws
  // std::invalid_argument for a bad config (setup time).
  ServoLoop(device::HapticDevice& device, const ServoConfig& config, CommandSink* sink = nullptr);

  // The network thread publishes feedback here (single writer); the tick is the single reader.
  concurrency::TripleBuffer<Feedback>& feedback_input() noexcept { return feedback_; }

  // One tick at servo clock now_ns (CLOCK_MONOTONIC, or a virtual clock). Returns this tick's
  // trace row (valid until the next tick).
  const TraceRow& tick(std::int64_t now_ns) noexcept;

  double period() const noexcept { return period_; }
  device::HapticDevice& device() noexcept { return device_; }
  std::uint64_t ticks() const noexcept { return ticks_; }
  double peak_device_force() const noexcept { return peak_force_; }
  Eigen::Vector3d force_variance() const noexcept { return variance_.value(); }  // Eq. 2
  std::uint64_t accepted_feedback() const noexcept { return accepted_; }
  std::uint64_t rejected_feedback() const noexcept { return rejected_; }
  std::uint64_t device_faults() const noexcept { return device_faults_; }
  const ForceSafety& safety() const noexcept { return safety_; }
  const haptics::ForceMap& map() const noexcept { return map_; }
  const render::ContactModelBlender& blender() const noexcept { return blender_; }
  const haptics::ForceSmoother& smoother() const noexcept { return smoother_; }
  const FeedbackWatchdog& watchdog() const noexcept { return watchdog_; }
  const PassivityController& passivity() const noexcept { return passivity_; }

 private:
  void accept(const Feedback& feedback, std::int64_t now_ns) noexcept;
  Eigen::Vector3d map(const Eigen::Vector3d& f) const noexcept {
    return config_.map_enabled ? map_.apply(f) : f;
  }

  device::HapticDevice& device_;
  ServoConfig config_;
  CommandSink* sink_;
  double period_;
  concurrency::TripleBuffer<Feedback> feedback_;
  render::ContactModelBlender blender_;
  haptics::ForceMap map_;
  haptics::CommonForceEstimator common_force_;
  haptics::ForceSmoother smoother_;
  FeedbackWatchdog watchdog_;
  PassivityController passivity_;
  ForceSafety safety_;
  haptics::ForceVarianceAccumulator variance_;

  Eigen::Vector3d max_stiffness_;  // the device's, N/m per axis
  double follow_alpha_ = 1;        // per-tick step of the common-force follower
  double followed_common_force_;   // what the map uses, N
  std::uint64_t ticks_ = 0;
  std::uint64_t last_feedback_seq_ = 0;
  std::int64_t last_receive_ns_ = 0;
  std::uint64_t last_command_seq_ = 0;  // the command the feedback in use was computed from
  std::int64_t last_command_time_ns_ = 0;
  bool feedback_fault_ = false;  // set by accept() for the tick it happens in
  Eigen::Vector3d response_force_ = Eigen::Vector3d::Zero();  // response-force path, unmapped
  Eigen::Vector3d mapped_response_ = Eigen::Vector3d::Zero();
  double peak_force_ = 0;
  std::uint64_t accepted_ = 0, rejected_ = 0, device_faults_ = 0;
  TraceRow row_;
};

// ---- Timing loop ----

struct RunOptions {
  double duration_s = 5.0;     // > 0
  bool virtual_clock = false;  // deterministic stepping, no sleeping (tests, offline runs)
  concurrency::SpscRing<TraceRow>* trace = nullptr;  // rows go here (a TraceWriter drains it)
  const std::atomic<bool>* stop = nullptr;           // set from elsewhere to end early
};

struct RunStats {
  std::uint64_t ticks = 0;
  std::uint64_t overruns = 0;  // ticks whose deadline had already passed when their work ended
  double tick_work_us_median = 0, tick_work_us_p99 = 0, tick_work_us_max = 0;
  double lateness_us_median = 0, lateness_us_p99 = 0, lateness_us_max = 0;  // wake-up - deadline
  std::uint64_t dropped_trace_rows = 0;
  double peak_device_force_n = 0;
  Eigen::Vector3d variance = Eigen::Vector3d::Zero();
  // The device's own thread ran the ticks (HapticDevice::own_clock()); its scheduling policy
  // (SCHED_*) and priority as found on the first tick.
  bool device_clock = false;
  int tick_thread_policy = -1, tick_thread_priority = 0;
};

// Runs ticks at loop.period() for duration_s. Real clock: clock_nanosleep(TIMER_ABSTIME) on
// CLOCK_MONOTONIC to each deadline; an overrun (the next deadline already passed) skips the missed
// periods instead of bursting ticks to catch up, keeping the phase. Tick work (read to write,
// excluding the wait) and lateness (how late the sleep returned) go into fixed-size histograms.
// Virtual clock: now = start + k * period, no sleeping, lateness 0.
// A device with its own clock (and no virtual clock): the device's thread runs each tick, this
// thread waits (sleeping) until duration_s worth of ticks ran or `stop`; lateness is how much
// more than one period passed since the previous tick, an overrun a tick whose work ended past
// one period after its start.
RunStats run(ServoLoop& loop, const RunOptions& options);

// CLOCK_MONOTONIC in ns.
std::int64_t monotonic_ns() noexcept;

}  // namespace hvss::servo
