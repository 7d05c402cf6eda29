#include "client/servo/servo_loop.h"

#include "client/render/stiffness_limit.h"
#include "common/stats/log_histogram.h"

#include <sched.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace hvss::servo {
namespace {

template <std::size_t N>
bool finite(const std::array<double, N>& a) noexcept {
  return std::all_of(a.begin(), a.end(), [](double v) { return std::isfinite(v); });
}

Eigen::Vector3d vec(const std::array<double, 3>& a) noexcept { return {a[0], a[1], a[2]}; }
std::array<double, 3> arr(const Eigen::Vector3d& v) noexcept { return {v.x(), v.y(), v.z()}; }

double checked_period(double rate_hz) {
  if (!std::isfinite(rate_hz) || rate_hz <= 0)
    throw std::invalid_argument("ServoConfig: rate_hz must be > 0");
  return 1.0 / rate_hz;
}

ForceSafetyConfig safety_config(const device::HapticDevice& device, const ServoConfig& config) {
  return {device.limits().max_force, config.max_force_rate, checked_period(config.rate_hz)};
}

PassivityConfig passivity_config(const device::HapticDevice& device, const ServoConfig& config) {
  PassivityConfig c = config.passivity;
  c.period_s = checked_period(config.rate_hz);
  c.max_force = device.limits().max_force;
  return c;
}

}  // namespace

bool is_finite(const Feedback& f) noexcept { return finite(f.force) && render::is_finite(f.model); }

std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

ServoLoop::ServoLoop(device::HapticDevice& device, const ServoConfig& config, CommandSink* sink)
    : device_(device),
      config_(config),
      sink_(sink),
      period_(checked_period(config.rate_hz)),
      blender_(config.model_fade_ticks),
      map_(config.map),
      common_force_(config.common_force),
      smoother_(config.smooth_steps),
      watchdog_(config.watchdog),
      passivity_(passivity_config(device, config)),
      safety_(safety_config(device, config)),
      max_stiffness_(device.limits().max_stiffness),
      followed_common_force_(map_.common_force()) {
  if (!std::isfinite(config.common_force_follow_s) || config.common_force_follow_s < 0)
    throw std::invalid_argument("ServoConfig: common_force_follow_s must be finite and >= 0");
  if (config.common_force_follow_s > 0)
    follow_alpha_ = -std::expm1(-period_ / config.common_force_follow_s);
}

void ServoLoop::accept(const Feedback& fb, std::int64_t now_ns) noexcept {
  last_feedback_seq_ = fb.seq;
  last_receive_ns_ = fb.receive_time_ns;
  last_command_seq_ = fb.command_seq;
  last_command_time_ns_ = fb.command_device_time_ns;
  if (!is_finite(fb)) {
    ++rejected_;
    feedback_fault_ = true;
    blender_.reset();
    smoother_.reset();
    response_force_.setZero();
    mapped_response_.setZero();
    return;
  }
  ++accepted_;
  watchdog_.feedback(now_ns);  // a bad packet is no sign of a live server
  const bool local = config_.use_local_model && fb.model.valid;
  // Local-model path: fade to the new model (or out, to no force).
  // The felt stiffness is the map's slope times the model's: keep it within the device's.
  const double gain = config_.map_enabled ? map_.slope_at_zero() : 1.0;
  blender_.set_target(!local ? render::LocalContactModel{}
                      : config_.limit_rendered_stiffness
                          ? render::limit_stiffness(fb.model, gain, max_stiffness_)
                          : fb.model);
  // Response-force path: Algorithm II, one submit per new packet (zero while the model renders).
  response_force_ = local ? Eigen::Vector3d::Zero() : vec(fb.force);
  mapped_response_ = map(response_force_);
  smoother_.submit(mapped_response_);
}

const TraceRow& ServoLoop::tick(std::int64_t now_ns) noexcept {
  const device::DeviceState state = device_.read();
  ++ticks_;

  ToolCommand command;
  command.seq = ticks_;
  command.device_time_ns = now_ns;
  command.position = arr(state.position);
  command.velocity = arr(state.velocity);
  command.buttons = state.buttons;
  // row_ still holds the previous tick: its forces travel with this command.
  command.forces_seq = row_.command_seq;
  command.response = row_.response;
  command.mapped = row_.mapped;
  command.device = row_.device;
  command.device_variance = arr(variance_.value());
  if (sink_ != nullptr && !state.fault) sink_->publish(command);

  feedback_fault_ = false;
  if (feedback_.take() && feedback_.latest().seq != last_feedback_seq_)
    accept(feedback_.latest(), now_ns);

  blender_.tick();
  const Eigen::Vector3d local = blender_.evaluate(state.position);
  const Eigen::Vector3d response = local + response_force_;
  common_force_.add(response, period_);
  if (config_.adaptive_common_force) {
    // First-order lag in log c (exact discretisation): the map's gain 1/c never jumps.
    const double target = common_force_.common_force();
    if (std::isfinite(target) && target > 0)
      followed_common_force_ *= std::exp(follow_alpha_ * std::log(target / followed_common_force_));
    map_.set_common_force(followed_common_force_);
  }
  const Eigen::Vector3d mapped_local = map(local);
  const Eigen::Vector3d smoothed = smoother_.tick();

  // Watchdog: scale only, never extrapolate (feedback_watchdog.h).
  const double scale = config_.watchdog_enabled ? watchdog_.update(now_ns) : 1.0;
  Eigen::Vector3d guarded = scale * (mapped_local + smoothed);
  // Passivity guard on the device port (passivity_controller.h), before the safety stage. Once
  // the watchdog has faded the force out completely, no world is rendered: the port is open (no
  // force, no energy exchanged), and the observer's books are closed. Running the controller on
  // would turn an energy deficit of the lost session into damping in free space -- a drag of up
  // to 80 N s/m with no server behind it (found by the server kill fault test's question,
  // tests/unit/stability/servo_guard_test.cc) -- and would carry it into the next server's first
  // contact; the next server starts a new contact with fresh books.
  const bool port_open = config_.watchdog_enabled && scale == 0.0;
  if (config_.passivity_enabled) {
    if (port_open)
      passivity_.reset();
    else
      guarded = passivity_.apply(guarded, state.velocity);
  }

  Eigen::Vector3d force;
  if (state.fault) {
    ++device_faults_;
    force = safety_.fault();
  } else if (feedback_fault_) {
    force = safety_.fault();
  } else {
    force = safety_.apply(guarded);
  }
  if (config_.passivity_enabled && !port_open) passivity_.written(force);  // what it holds
  device_.write(force);

  peak_force_ = std::max(peak_force_, force.norm());
  variance_.add(force);

  row_.time = state.time;
  row_.position = command.position;
  row_.command_seq = command.seq;
  row_.feedback_seq = last_feedback_seq_;
  row_.feedback_age_ms =
      last_feedback_seq_ == 0 ? -1.0 : static_cast<double>(now_ns - last_receive_ns_) * 1e-6;
  row_.response = arr(response);
  row_.mapped = arr(mapped_local + mapped_response_);
  row_.device = arr(force);
  row_.model_age_ms =
      last_command_seq_ == 0 ? -1.0 : static_cast<double>(now_ns - last_command_time_ns_) * 1e-6;
  row_.watchdog_scale = scale;
  row_.energy_j = config_.passivity_enabled ? passivity_.energy() : 0.0;
  row_.damping_ns_m = config_.passivity_enabled ? passivity_.damping() : 0.0;
  return row_;
}

namespace {

void finish(RunStats& stats, const stats::LogHistogram& work_us, const stats::LogHistogram& late_us,
            const ServoLoop& loop) {
  stats.tick_work_us_median = work_us.quantile(0.5);
  stats.tick_work_us_p99 = work_us.quantile(0.99);
  stats.tick_work_us_max = work_us.max();
  stats.lateness_us_median = late_us.quantile(0.5);
  stats.lateness_us_p99 = late_us.quantile(0.99);
  stats.lateness_us_max = late_us.max();
  stats.peak_device_force_n = loop.peak_device_force();
  stats.variance = loop.force_variance();
}

// What the device's thread and the waiting thread share in a device-clocked run. The device's
// thread alone touches everything but `done` until stop_ticks() has returned.
struct ClockedRun {
  ClockedRun(ServoLoop& l, const RunOptions& o, std::size_t n, std::int64_t period)
      : loop(l), options(o), planned(n), period_ns(period) {}
  ServoLoop& loop;
  const RunOptions& options;
  std::size_t planned;
  std::int64_t period_ns;
  stats::LogHistogram work_us, late_us;
  RunStats stats;
  std::int64_t previous_ns = 0;
  std::atomic<bool> done{false};
};

void clocked_tick(void* context) noexcept {
  auto& r = *static_cast<ClockedRun*>(context);
  if (r.done.load(std::memory_order_relaxed)) return;  // the device renders zero force
  const std::int64_t now = monotonic_ns();
  if (r.stats.ticks == 0) {
    sched_param p{};
    r.stats.tick_thread_policy = sched_getscheduler(0) & ~SCHED_RESET_ON_FORK;
    if (sched_getparam(0, &p) == 0) r.stats.tick_thread_priority = p.sched_priority;
  } else {
    r.late_us.add(
        static_cast<double>(std::max<std::int64_t>(0, now - r.previous_ns - r.period_ns)) * 1e-3);
  }
  r.previous_ns = now;
  const TraceRow& row = r.loop.tick(now);
  const std::int64_t end = monotonic_ns();
  r.work_us.add(static_cast<double>(end - now) * 1e-3);
  if (r.options.trace != nullptr && !r.options.trace->try_push(row)) ++r.stats.dropped_trace_rows;
  if (end > now + r.period_ns) ++r.stats.overruns;
  if (++r.stats.ticks >= r.planned) r.done.store(true, std::memory_order_release);
}

RunStats run_on_device_clock(ServoLoop& loop, device::DeviceClock& clock, const RunOptions& options,
                             std::size_t planned) {
  ClockedRun r(loop, options, planned,
               static_cast<std::int64_t>(std::llround(clock.period_s() * 1e9)));
  r.stats.device_clock = true;
  clock.start_ticks(clocked_tick, &r);
  const timespec slice{0, 10'000'000};
  while (!r.done.load(std::memory_order_acquire) &&
         !(options.stop != nullptr && options.stop->load(std::memory_order_relaxed))) {
    nanosleep(&slice, nullptr);
  }
  clock.stop_ticks();
  finish(r.stats, r.work_us, r.late_us, loop);
  return r.stats;
}

}  // namespace

RunStats run(ServoLoop& loop, const RunOptions& options) {
  if (!(options.duration_s > 0)) throw std::invalid_argument("run: duration must be > 0");
  const auto period_ns = static_cast<std::int64_t>(std::llround(loop.period() * 1e9));
  const auto planned = static_cast<std::size_t>(std::llround(options.duration_s / loop.period()));
  if (auto* clock = loop.device().own_clock(); clock != nullptr && !options.virtual_clock)
    return run_on_device_clock(loop, *clock, options, planned);
  stats::LogHistogram work_us, late_us;  // fixed size: a session of any length

  RunStats stats;
  const std::int64_t start = options.virtual_clock ? 0 : monotonic_ns() + period_ns;
  std::int64_t deadline = start;
  for (std::size_t k = 0; k < planned; ++k) {
    if (options.stop != nullptr && options.stop->load(std::memory_order_relaxed)) break;
    std::int64_t woke = deadline;
    if (!options.virtual_clock) {
      const timespec ts{static_cast<time_t>(deadline / 1'000'000'000),
                        static_cast<long>(deadline % 1'000'000'000)};
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
      }
      woke = monotonic_ns();
    }
    // Work is measured on the real clock in both modes: it is what the tick costs.
    const std::int64_t begin = monotonic_ns();
    const TraceRow& row = loop.tick(woke);
    const std::int64_t end = monotonic_ns();
    work_us.add(static_cast<double>(end - begin) * 1e-3);
    if (!options.virtual_clock) late_us.add(static_cast<double>(woke - deadline) * 1e-3);
    if (options.trace != nullptr && !options.trace->try_push(row)) ++stats.dropped_trace_rows;
    ++stats.ticks;
    deadline += period_ns;
    if (!options.virtual_clock && end > deadline) {
      // Overrun: the next tick runs at once, but whole missed periods are skipped (no burst of
      // catch-up ticks) and the phase is kept.
      ++stats.overruns;
      deadline += (end - deadline) / period_ns * period_ns;
    }
  }
  finish(stats, work_us, late_us, loop);
  return stats;
}

}  // namespace hvss::servo
