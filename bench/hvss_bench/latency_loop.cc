#include "bench/hvss_bench/latency_loop.h"

#include "client/device/simulated_phantom.h"
#include "client/servo/servo_loop.h"
#include "common/netsim/delay_line.h"
#include "common/transport/topics.h"
#include "common/transport/wire_values.h"
#include "server/loop/press_path.h"
#include "server/loop/simulation.h"
#include "server/scene/tissue_scene.h"
#include "server/session/session.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace hvss::bench {
namespace {

constexpr std::int64_t kServoPeriodNs = 1'000'000;  // 1 kHz, the client's rate

netsim::DelayLineConfig line_config(const LatencyCase& c, const LatencyOptions& o, int direction) {
  netsim::DelayLineConfig l;
  l.delay_s = c.delay_s;
  if (c.jitter_s > 0) {
    // Uniform: bounded (a = sqrt(3) sigma <= delay for sigma <= 0.57 delay), so no clamping.
    // FIFO: a link queue never delivers a message before the one sent ahead of it, and the
    // servo and server take the latest arrival as the newest (DDS keep-last 1).
    l.jitter = {netsim::Jitter::uniform, c.jitter_s, 0};
  }
  if (c.loss > 0) {
    // Gilbert's model: lost in the bad state, never in the good one; bursts of mean length 1/r
    // and a stationary loss rate p / (p + r).
    const double r = 1.0 / o.loss_burst_messages;
    l.loss.model = netsim::Loss::gilbert_elliott;
    l.loss.p_bad_to_good = r;
    l.loss.p_good_to_bad = c.loss * r / (1.0 - c.loss);
    l.loss.loss_in_good = 0;
    l.loss.loss_in_bad = 1;
  }
  l.order = netsim::Order::fifo;
  // Same seed for every strategy: the strategies meet the same network.
  l.seed = o.seed * 2 + static_cast<std::uint64_t>(direction);
  // 200 ms + jitter at 1 kHz in flight, with room.
  l.capacity = static_cast<std::size_t>(std::ceil((c.delay_s + 4 * c.jitter_s) * 1e3)) + 64;
  return l;
}

servo::ServoConfig servo_config(Strategy s, const LatencyOptions& o, double server_period_s) {
  servo::ServoConfig c;  // the client's defaults (hvss-client) unless the strategy says otherwise
  c.map_enabled = o.map;
  if (o.model_fade_ticks > 0) c.model_fade_ticks = o.model_fade_ticks;
  if (o.common_force_follow_s >= 0) c.common_force_follow_s = o.common_force_follow_s;
  c.limit_rendered_stiffness = o.limit_rendered_stiffness;
  if (o.common_force_hysteresis >= 1) c.common_force.mode_hysteresis = o.common_force_hysteresis;
  switch (s) {
    case Strategy::naive:
      // Hold the last response force: the paper's response-force path with a one-tick "ramp",
      // i.e. a zero-order hold of each new packet (the 64-tick smoother would add its own lag).
      c.use_local_model = false;
      c.smooth_steps = 1;
      break;
    case Strategy::local_model:
      c.use_local_model = true;
      break;
    case Strategy::local_model_guard:
      c.use_local_model = true;
      c.watchdog_enabled = true;
      c.watchdog.server_period_s = server_period_s;
      c.passivity_enabled = true;
      break;
  }
  return c;
}

// The servo publishes each tick's command here; it enters the client -> server line at the
// command's own device time (the tick's virtual now).
class LineSink final : public servo::CommandSink {
 public:
  explicit LineSink(netsim::TypedDelayLine<servo::ToolCommand>& line) : line_(line) {}
  void publish(const servo::ToolCommand& command) noexcept override {
    if (line_.push(command.device_time_ns, command) == netsim::PushResult::lost) ++lost_;
  }
  std::uint64_t lost() const { return lost_; }

 private:
  netsim::TypedDelayLine<servo::ToolCommand>& line_;
  std::uint64_t lost_ = 0;
};

// Counts reversals of a signal larger than a hysteresis: a press, a stroke and a release give a
// handful; a limit cycle gives two per period.
int count_swings(const std::vector<double>& signal, double hysteresis) {
  if (signal.empty()) return 0;
  int swings = 0, direction = 0;  // +1 rising, -1 falling, 0 not yet known
  double extreme = signal.front();
  for (const double v : signal) {
    if (direction >= 0 && v > extreme) {
      extreme = v;
      if (direction == 0 && v - signal.front() > hysteresis) direction = 1;
    } else if (direction <= 0 && v < extreme) {
      extreme = v;
      if (direction == 0 && signal.front() - v > hysteresis) direction = -1;
    }
    if (direction == 1 && extreme - v > hysteresis) {
      ++swings;
      direction = -1;
      extreme = v;
    } else if (direction == -1 && v - extreme > hysteresis) {
      ++swings;
      direction = 1;
      extreme = v;
    }
  }
  return swings;
}

// Contact episodes of |F|: rises above `touch` after having been below `release` (or at the
// start). The press_tumour path touches the tumour once; a tool bouncing off the wall (a limit
// cycle through release, the usual way a delayed wall oscillates) gives one episode per bounce.
int count_episodes(const std::vector<double>& signal, double touch, double release) {
  int episodes = 0;
  bool released = true;
  for (const double v : signal) {
    if (released && v > touch) {
      ++episodes;
      released = false;
    } else if (!released && v < release) {
      released = true;
    }
  }
  return episodes;
}

}  // namespace

const char* to_string(Strategy s) {
  switch (s) {
    case Strategy::naive:
      return "naive";
    case Strategy::local_model:
      return "local_model";
    case Strategy::local_model_guard:
      return "local_model_guard";
  }
  return "?";
}

Strategy strategy_from_string(const std::string& name) {
  for (const Strategy s : {Strategy::naive, Strategy::local_model, Strategy::local_model_guard}) {
    if (name == to_string(s)) return s;
  }
  throw std::invalid_argument("unknown strategy '" + name + "'");
}

double rms_error_rel(const std::vector<Eigen::Vector3d>& run,
                     const std::vector<Eigen::Vector3d>& reference) {
  const std::size_t n = std::min(run.size(), reference.size());
  if (n == 0) return 0;
  double sum = 0, peak = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sum += (run[i] - reference[i]).squaredNorm();
    peak = std::max(peak, reference[i].norm());
  }
  const double rms = std::sqrt(sum / static_cast<double>(n));
  return peak > 0 ? rms / peak : (rms > 0 ? INFINITY : 0.0);
}

double rms_error_contact_rel(const std::vector<Eigen::Vector3d>& run,
                             const std::vector<Eigen::Vector3d>& reference,
                             double contact_fraction) {
  const std::size_t n = std::min(run.size(), reference.size());
  double peak = 0;
  for (std::size_t i = 0; i < n; ++i) peak = std::max(peak, reference[i].norm());
  double error = 0, force = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (peak == 0 || reference[i].norm() < contact_fraction * peak) continue;
    error += (run[i] - reference[i]).squaredNorm();
    force += reference[i].squaredNorm();
  }
  return force > 0 ? std::sqrt(error / force) : 0.0;
}

LatencyRun run_latency_case(const v1::Scene& scene, const scene::SceneMeshes& meshes,
                            const LatencyCase& c, const LatencyOptions& o,
                            const VerdictRules& rules) {
  const auto wall0 = std::chrono::steady_clock::now();
  auto tissue = scene::build_tissue_scene(scene, meshes);
  const loop::Trajectory path = loop::press_tumour_path(tissue);
  loop::Simulation sim(scene, std::move(tissue));

  if (!(o.start_s >= 0) || o.start_s >= path.duration())
    throw std::invalid_argument("latency: --start must lie on the path");
  const double duration = o.duration_s > 0 ? std::min(o.duration_s, path.duration() - o.start_s)
                                           : path.duration() - o.start_s;
  const auto ticks = static_cast<std::size_t>(std::llround(duration * 1e3));

  // Device coordinates are scene coordinates (client/app/main.cc with --server).
  device::SimulatedPhantomConfig dc;
  dc.servo_period = static_cast<double>(kServoPeriodNs) * 1e-9;
  dc.initial_position = path.position(o.start_s);
  const double t0 = o.start_s;
  device::SimulatedPhantom phantom(dc, [&path, t0](double t) { return path.position(t0 + t); });
  const double ceiling =
      o.map ? std::min(servo::ServoConfig{}.map.force_threshold, phantom.limits().max_force)
            : phantom.limits().max_force;

  netsim::TypedDelayLine<servo::ToolCommand> up(line_config(c, o, 0));
  netsim::TypedDelayLine<servo::Feedback> down(line_config(c, o, 1));
  LineSink sink(up);
  servo::ServoLoop loop(phantom, servo_config(c.strategy, o, sim.period()), &sink);

  // The server side: the session core hvss-server runs (server/session/session.h), one seat,
  // fed and read through the same wire conversions as the processes (common/transport/
  // wire_values.h); only DDS is left out.
  session::SessionOptions session_options;
  session_options.lease_ns = std::int64_t{transport::kCommandLeaseMs} * 1'000'000;
  session_options.stiffness.source =
      o.stiffness_source == "secant"    ? session::StiffnessSource::secant
      : o.stiffness_source == "bounded" ? session::StiffnessSource::bounded
                                        : session::StiffnessSource::method;
  session::Session server(sim, scene, session_options);
  const auto server_period_ns = static_cast<std::int64_t>(std::llround(sim.period() * 1e9));
  std::int64_t next_server_ns = 0;
  v1::ToolCommand wire_command;
  v1::Feedback wire_feedback;
  session::SeatCommand latest_command;
  const session::SeatCommand* newest[1] = {nullptr};

  LatencyRun run;
  run.c = c;
  run.device_force.reserve(ticks);
  if (o.keep_trace) run.trace.reserve(ticks);
  std::vector<double> magnitude;
  magnitude.reserve(ticks);
  bool finite = true;
  double energy = 0, min_energy = 0, limit_run = 0, round_trip_sum = 0;
  std::uint64_t round_trips = 0;
  const double dt = static_cast<double>(kServoPeriodNs) * 1e-9;

  for (std::size_t k = 0; k < ticks; ++k) {
    const auto now = static_cast<std::int64_t>(k) * kServoPeriodNs;
    // Feedback that has arrived by now; the buffer keeps the latest (DDS keep-last 1).
    while (auto fb = down.pop_ready(now)) {
      fb->receive_time_ns = now;
      loop.feedback_input().publish(*fb);
    }
    const servo::TraceRow& row = loop.tick(now);
    if (o.keep_trace) run.trace.push_back(row);
    const Eigen::Vector3d force(row.device[0], row.device[1], row.device[2]);
    // Passivity observer on the real port, independent of the strategy's own guard: the force
    // the mechanism held over the period that just ran times the velocity over that period (the
    // device's semi-implicit step makes both exact), so E is the energy the hand put into the
    // virtual side (>= 0: passive so far).
    energy -= phantom.applied_force().dot(phantom.true_velocity()) * dt;
    min_energy = std::min(min_energy, energy);
    if (!force.allFinite()) finite = false;
    run.device_force.push_back(force);
    magnitude.push_back(force.norm());
    limit_run = force.norm() >= rules.limit_fraction * ceiling ? limit_run + dt : 0.0;
    run.force_limit_s = std::max(run.force_limit_s, limit_run);
    if (row.model_age_ms >= 0) {
      round_trip_sum += row.model_age_ms;
      ++round_trips;
    }

    // Server steps due by now, each on the latest command delivered by its own time (received
    // at its arrival, as a reader stamps it).
    while (next_server_ns <= now) {
      while (auto cmd = up.pop_ready(next_server_ns)) {
        transport::to_wire(*cmd, wire_command);
        latest_command = transport::seat_command(wire_command, next_server_ns);
        newest[0] = &latest_command;
      }
      const session::SeatStep& seat = server.step(newest, next_server_ns)[0];
      const loop::StepResult& r = seat.result;
      if (!r.finite || !r.force.allFinite()) finite = false;
      run.max_penetration_m = std::max(run.max_penetration_m, r.penetration);
      if (o.keep_trace) {
        run.server_trace.push_back({static_cast<double>(next_server_ns) * 1e-9,
                                    seat.present ? seat.feedback.command_seq : 0, r.tool, r.force,
                                    seat.present && seat.feedback.model.valid,
                                    seat.normal_stiffness});
      }
      if (seat.present) {  // a seat not (yet) present is sent nothing, as by hvss-server
        transport::to_wire(seat.feedback, wire_feedback);
        const servo::Feedback fb = transport::feedback(wire_feedback, seat.feedback.seq, 0);
        if (down.push(next_server_ns, fb) == netsim::PushResult::lost) ++run.feedback_lost;
      }
      next_server_ns += server_period_ns;
    }
  }

  run.variance = loop.force_variance();
  run.peak_force_n = loop.peak_device_force();
  run.energy_j = energy;
  run.min_energy_j = min_energy;
  run.commands_lost = sink.lost();
  run.watchdog_timeouts = loop.watchdog().timeouts();
  run.guard_ticks = loop.passivity().active_ticks();
  run.mean_round_trip_ms = round_trips ? round_trip_sum / static_cast<double>(round_trips) : 0;
  run.force_swings = count_swings(
      magnitude, std::max(rules.swing_floor_n, rules.swing_fraction * run.peak_force_n));
  run.contact_episodes = count_episodes(magnitude, rules.touch_fraction * run.peak_force_n,
                                        rules.release_fraction * run.peak_force_n);

  // Verdict. Each criterion is a way a haptic loop fails that a user would feel:
  //  nan         a non-finite force or tissue state (or a packet the servo had to reject);
  //  force_limit the force sits at the ceiling of the pipeline (the map's T, or the device's
  //              peak force without the map) for limit_time_s: a runaway clipped by saturation;
  //  energy      the port's running energy went below -tolerance at some tick (its minimum over
  //              the run, not its final value, which a passivity controller drives back to ~0):
  //              the virtual side gave the hand more than it took up to then, the signature of an
  //              active (delayed) wall;
  //  oscillation the tool bounces (more contact episodes than the one touch of the path), or |F|
  //              swings by a quarter of its peak more often than a press / stroke / release can
  //              explain: a limit cycle. (Small ripple from stroking over the mesh is not one.)
  std::string reason;
  auto fail = [&reason](const char* what) {
    if (!reason.empty()) reason += '+';
    reason += what;
  };
  if (!finite || loop.rejected_feedback() > 0) fail("nan");
  if (run.force_limit_s >= rules.limit_time_s) fail("force_limit");
  if (run.min_energy_j < -rules.energy_tolerance_j) fail("energy");
  if (run.force_swings > rules.max_swings || run.contact_episodes > rules.max_episodes)
    fail("oscillation");
  run.stable = reason.empty();
  run.reason = run.stable ? "ok" : reason;
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return run;
}

}  // namespace hvss::bench
