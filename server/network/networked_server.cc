#include "server/network/networked_server.h"

#include "common/stats/log_histogram.h"
#include "common/stats/thread_cpu_time.h"
#include "common/transport/clock.h"
#include "common/transport/mesh_codec.h"
#include "common/transport/participant.h"
#include "common/transport/reader.h"
#include "common/transport/wire_values.h"
#include "common/transport/writer.h"
#include "server/network/fixed_rate_schedule.h"
#include "server/network/seat_inbox.h"
#include "server/session/session.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <ctime>
#include <thread>
#include <vector>

namespace hvss::network {
namespace {

using transport::monotonic_ns;

// How long a stopping server waits for its readers to acknowledge the final mesh and status.
constexpr std::chrono::milliseconds kFinalAckTimeout{2000};

timespec to_timespec(int64_t ns) {
  return {static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
}

// Positions of one body of the tissue model as the flat x0 y0 z0 x1 ... array mesh_codec wants.
void flatten(const scene::TissueScene& tissue, int body, std::vector<double>& out) {
  const auto all = tissue.model.positions();
  const int first = tissue.model.node_offset(body), count = tissue.model.node_count(body);
  out.resize(3 * static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    for (int c = 0; c < 3; ++c) out[3 * static_cast<std::size_t>(i) + c] = all[first + i][c];
  }
}

// What the simulation thread reports to the status thread while running: relaxed atomics,
// statistics only (the thread's own results are read after join()).
struct LiveCounters {
  std::atomic<uint64_t> steps{0};
  std::atomic<uint64_t> step_ns_sum{0};
  std::atomic<uint64_t> step_ns_max{0};  // since the status thread last reset it
  std::atomic<uint64_t> overruns{0};
  std::atomic<uint64_t> last_command_seq{0};  // seat 0's
  std::atomic<uint64_t> connected_seats{0};   // bit s: seat s's tool is in the scene
};

struct MeshStream {
  uint32_t id = 0;
  int body = 0;
  transport::MeshDeltaEncoder encoder;
  std::vector<double> positions;
  uint64_t last_step = 0;  // step of the last keyframe or delta written
};

// Step index of the k-th event of a `hz` stream on a `rate`-Hz step grid: rounding k * rate / hz
// keeps the stream's average rate exact (60 Hz on a 500 Hz server alternates 8 and 9 steps)
// instead of the nearest whole divisor's (62.5 Hz).
uint64_t event_step(uint64_t k, double rate, double hz) {
  return static_cast<uint64_t>(std::llround(static_cast<double>(k) * rate / hz));
}

class Server {
 public:
  Server(loop::Simulation& sim, const v1::Scene& scene, const NetworkedServerOptions& options)
      : sim_(sim),
        scene_(scene),
        options_(options),
        domain_(options.domain, options.dds),
        participant_(domain_, options.session, {.impairment = options.impairment}),
        seats_(sim.tool_count()),
        inbox_(seats_),
        seat_clients_(std::make_unique<std::atomic<uint64_t>[]>(static_cast<std::size_t>(seats_))),
        commands_(participant_, {.seat = std::nullopt,
                                 .on_sample = [this](const auto& c) { inbox_.deliver(c); }}),
        feedback_writer_(participant_),
        status_writer_(participant_),
        keyframe_writer_(participant_),
        delta_writer_(participant_) {
    const double rate = scene.timing().server_rate_hz();
    period_ns_ = static_cast<int64_t>(std::llround(1e9 / rate));
    // Mesh events at most once per step.
    mesh_hz_ = std::min(options.mesh_rate_hz, rate);
    keyframe_hz_ =
        options.keyframe_interval_s > 0 ? std::min(1.0 / options.keyframe_interval_s, rate) : 0.0;
    next_mesh_step_ = mesh_hz_ > 0 ? std::max<uint64_t>(1, event_step(1, rate, mesh_hz_)) : 0;
    next_keyframe_step_ =
        keyframe_hz_ > 0 ? std::max<uint64_t>(1, event_step(1, rate, keyframe_hz_)) : 0;
    summary_.mesh_error_bound_m = std::max(options.mesh_scale_m / 2, options.mesh_threshold_m);
    injected_delay_s_ = netsim::round_trip_delay_s(options.impairment);
    const auto& model = sim.tissue().model;
    for (int b = 0; b < model.body_count(); ++b) {
      meshes_.push_back(
          {static_cast<uint32_t>(b),
           b,
           transport::MeshDeltaEncoder(options.mesh_scale_m, options.mesh_threshold_m),
           {}});
    }
  }

  NetworkedServerSummary run(const sigset_t& signals) {
    publish_keyframes();
    write_status(v1::SESSION_RUNNING);
    spdlog::info(
        "networked server: domain {} session '{}' (DDS config: {}), {} Hz, deformation {}, force "
        "{}, seats 0-{} (lease {} ms), mesh deltas {}",
        options_.domain, options_.session, transport::to_string(domain_.config_source()),
        scene_.timing().server_rate_hz(), sim_.deformation_name(), sim_.force_name(), seats_ - 1,
        transport::kCommandLeaseMs,
        mesh_hz_ > 0 ? fmt::format("at {} Hz", mesh_hz_) : std::string("off"));

    const int64_t t0 = monotonic_ns();
    std::thread sim_thread([this, t0] { simulate(t0); });
    const bool by_signal = wait_and_report(signals, t0);
    stop_.store(true, std::memory_order_relaxed);
    sim_thread.join();
    const int64_t t1 = monotonic_ns();
    // The simulation thread has ended: this thread now owns the mesh writers. Bring every
    // receiver to the final step, then say which step that is.
    publish_final_meshes(live_.steps.load());
    write_status(v1::SESSION_STOPPING);
    // Their readers must have them before this process (and its DDS history) is gone: DDS
    // retransmits what was lost meanwhile. Bounded, so a reader that died does not hold us up.
    if (!keyframe_writer_.wait_for_acks(kFinalAckTimeout) ||
        !status_writer_.wait_for_acks(kFinalAckTimeout))
      spdlog::warn("not every reader acknowledged the final mesh and status within {} ms",
                   kFinalAckTimeout.count());

    NetworkedServerSummary s = summary_;
    s.stopped_by_signal = by_signal;
    s.steps = live_.steps.load();
    s.overruns = live_.overruns.load();
    s.elapsed_s = static_cast<double>(t1 - t0) * 1e-9;
    s.rate_hz = s.elapsed_s > 0 ? static_cast<double>(s.steps) / s.elapsed_s : 0;
    s.step_us_median = step_us_.quantile(0.5);
    s.step_us_p99 = step_us_.quantile(0.99);
    s.step_us_max = step_us_.max();
    s.step_cpu_us_median = step_cpu_us_.quantile(0.5);
    s.step_cpu_us_p99 = step_cpu_us_.quantile(0.99);
    s.step_cpu_us_max = step_cpu_us_.max();
    s.commands_received = commands_.delivered();
    s.last_command_seq = live_.last_command_seq.load();
    for (int i = 0; i < seats_; ++i) {
      const session::SeatState& st = session_.seat(i);
      s.seats.push_back({static_cast<uint32_t>(i), inbox_.delivered(i), st.joins, st.leaves,
                         st.driver_changes, st.present_steps,
                         st.present || st.joins > 0 ? st.command.seq : 0});
    }
    const auto drops = commands_.drops();
    s.dropped["ToolCommand"] = drops.total() + inbox_.unknown_seat();
    if (inbox_.unknown_seat() > 0) s.dropped["ToolCommand.unknown_seat"] = inbox_.unknown_seat();
    for (std::size_t r = 0; r < transport::kDropReasonCount; ++r) {
      if (drops.by_reason[r] == 0) continue;
      s.dropped[std::string("ToolCommand.") +
                transport::to_string(static_cast<transport::DropReason>(r))] = drops.by_reason[r];
    }
    return s;
  }

 private:
  void publish_keyframes() {
    v1::MeshKeyframe kf;
    for (auto& m : meshes_) {
      flatten(sim_.tissue(), m.body, m.positions);
      transport::make_keyframe(m.id, sim_.tissue().model.body_name(m.body), 0, m.positions, kf);
      m.encoder.reset(kf);
      if (keyframe_writer_.write(m.id, 0, kf) == transport::WriteStatus::kOk) {
        ++summary_.mesh_keyframes_sent;
        summary_.mesh_keyframe_bytes += kf.ByteSizeLong();
      } else {
        ++summary_.write_failures;
      }
    }
  }

  // Main thread only (status_writer_ is not shared).
  void write_status(v1::SessionState state) {
    status_.Clear();
    status_.set_session(options_.session);
    status_.set_scene(scene_.name());
    const uint64_t connected = live_.connected_seats.load(std::memory_order_relaxed);
    for (int i = 0; i < seats_; ++i) {
      auto* seat = status_.add_seats();
      seat->set_seat(static_cast<uint32_t>(i));
      seat->set_connected(state == v1::SESSION_RUNNING && ((connected >> i) & 1u) != 0);
      if (seat->connected()) seat->set_client_id(seat_clients_[i].load(std::memory_order_relaxed));
    }
    status_.set_server_rate_hz(scene_.timing().server_rate_hz());
    status_.set_state(state);
    for (const auto& m : meshes_) status_.add_objects(sim_.tissue().model.body_name(m.body));
    status_.set_server_step(live_.steps.load(std::memory_order_relaxed));
    status_.set_measured_rate_hz(report_.rate_hz);
    status_.set_overruns(live_.overruns.load(std::memory_order_relaxed));
    status_.set_step_us_mean(report_.step_us_mean);
    status_.set_step_us_max(report_.step_us_max);
    status_.set_injected_delay_s(injected_delay_s_);
    status_.set_mesh_rate_hz(mesh_hz_);
    if (status_writer_.write(0, ++status_seq_, status_) != transport::WriteStatus::kOk) {
      spdlog::warn("SessionStatus write failed");
    }
  }

  // Main thread: one status line and one SessionStatus per second until the duration is over or
  // a signal arrives. Returns true when a signal ended the run.
  bool wait_and_report(const sigset_t& signals, int64_t t0) {
    const int64_t end =
        options_.duration_s > 0 ? t0 + static_cast<int64_t>(options_.duration_s * 1e9) : INT64_MAX;
    int64_t last = t0, next_report = t0 + 1'000'000'000;
    uint64_t last_steps = 0, last_sum = 0;
    for (;;) {
      const int64_t now = monotonic_ns();
      if (now >= end) return false;
      const timespec wait = to_timespec(std::max<int64_t>(0, std::min(end, next_report) - now));
      const int sig = sigtimedwait(&signals, nullptr, &wait);
      if (sig > 0) {
        spdlog::info("signal {}: stopping", sig);
        return true;
      }
      if (sig < 0 && errno != EAGAIN && errno != EINTR) return true;  // cannot wait: stop safely
      const int64_t t = monotonic_ns();
      if (t < next_report) continue;
      next_report += 1'000'000'000;
      const uint64_t steps = live_.steps.load(std::memory_order_relaxed);
      const uint64_t sum = live_.step_ns_sum.load(std::memory_order_relaxed);
      const uint64_t max_ns = live_.step_ns_max.exchange(0, std::memory_order_relaxed);
      const uint64_t n = steps - last_steps;
      const uint64_t connected = live_.connected_seats.load(std::memory_order_relaxed);
      std::string seats;
      for (int i = 0; i < seats_; ++i) {
        if (((connected >> i) & 1u) == 0) continue;
        if (!seats.empty()) seats += ',';
        seats += std::to_string(i);
      }
      report_.rate_hz = static_cast<double>(n) / (static_cast<double>(t - last) * 1e-9);
      report_.step_us_mean =
          n ? static_cast<double>(sum - last_sum) * 1e-3 / static_cast<double>(n) : 0.0;
      report_.step_us_max = static_cast<double>(max_ns) * 1e-3;
      spdlog::info(
          "step {}: {:.1f} Hz, step mean {:.0f} us max {:.0f} us, overruns {}, seats connected "
          "[{}] (seat 0 command seq {})",
          steps, report_.rate_hz, report_.step_us_mean, report_.step_us_max,
          live_.overruns.load(std::memory_order_relaxed), seats,
          live_.last_command_seq.load(std::memory_order_relaxed));
      write_status(v1::SESSION_RUNNING);
      last = t;
      last_steps = steps;
      last_sum = sum;
    }
  }

  // Simulation thread: the only user of sim_, session_, inbox_.newest(), feedback_writer_ and
  // delta_writer_ while it runs.
  void simulate(int64_t t0) {
    // First, before this thread's loop: said once, in one line.
    realtime::ScopedRealtime rt(options_.realtime, "simulation thread");
    spdlog::log(rt.report().refused.empty() ? spdlog::level::info : spdlog::level::warn, "{}",
                realtime::describe(rt.report()));
    std::vector<const session::SeatCommand*> newest(static_cast<std::size_t>(seats_), nullptr);
    v1::Feedback fb;
    v1::MeshDelta delta;
    FixedRateSchedule schedule(t0, period_ns_);
    uint64_t step = 0;
    while (!stop_.load(std::memory_order_relaxed)) {
      const timespec ts = to_timespec(schedule.deadline());
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
      }
      const int64_t begin = monotonic_ns();
      const double cpu_begin = stats::thread_cpu_seconds();
      for (int i = 0; i < seats_; ++i) newest[static_cast<std::size_t>(i)] = inbox_.newest(i);
      const auto seats = session_.step(newest, begin);
      step = session_.steps();
      // The guard's verdict is the step's, the same for every tool (loop/stability_guard.h).
      if (session_.health() != loop::StepHealth::kOk) ++summary_.guarded_steps;
      uint64_t connected = 0;
      for (int i = 0; i < seats_; ++i) {
        const session::SeatStep& seat = seats[static_cast<std::size_t>(i)];
        log_seat_event(i, seat.event, session_.seat(i));
        if (!seat.present) continue;
        connected |= uint64_t{1} << i;
        seat_clients_[i].store(seat.feedback.driver_client_id, std::memory_order_relaxed);
        const loop::StepResult& r = seat.result;
        if (!r.finite) ++summary_.non_finite_steps;
        if (r.contact) ++summary_.contact_steps;
        if (r.force_limited) ++summary_.force_limited_steps;
        summary_.peak_force_n = std::max(summary_.peak_force_n, r.force.norm());
        if (seat.feedback.model.valid) {
          const double kn = seat.normal_stiffness;
          ++summary_.model_steps;
          summary_.model_normal_stiffness_mean += (kn - summary_.model_normal_stiffness_mean) /
                                                  static_cast<double>(summary_.model_steps);
          summary_.model_normal_stiffness_max = std::max(summary_.model_normal_stiffness_max, kn);
        }
        fb.set_seat(static_cast<uint32_t>(i));
        transport::to_wire(seat.feedback, fb);
        fb.set_server_time_ns(monotonic_ns());  // the end of the step, as sent
        if (feedback_writer_.write(static_cast<uint32_t>(i), step, fb) ==
            transport::WriteStatus::kOk) {
          ++summary_.feedback_sent;
        } else {
          ++summary_.write_failures;
        }
      }
      live_.connected_seats.store(connected, std::memory_order_relaxed);
      publish_meshes(step, delta);

      const int64_t end = monotonic_ns();
      const auto ns = static_cast<uint64_t>(end - begin);
      step_us_.add(static_cast<double>(ns) * 1e-3);
      const double cpu_us = (stats::thread_cpu_seconds() - cpu_begin) * 1e6;
      step_cpu_us_.add(cpu_us);
      live_.step_ns_sum.fetch_add(ns, std::memory_order_relaxed);
      if (ns > live_.step_ns_max.load(std::memory_order_relaxed)) {
        live_.step_ns_max.store(ns, std::memory_order_relaxed);  // single writer: no CAS needed
      }
      live_.last_command_seq.store(session_.seat(0).command.seq, std::memory_order_relaxed);
      live_.steps.store(step, std::memory_order_relaxed);
      if (schedule.finish_step(end)) {
        live_.overruns.fetch_add(1, std::memory_order_relaxed);
        if (cpu_us * 1e3 > static_cast<double>(period_ns_)) ++summary_.cpu_bound_overruns;
      }
      summary_.skipped_periods = schedule.skipped();
      summary_.periods = schedule.periods();
      summary_.schedule_elapsed_s = static_cast<double>(end - t0) * 1e-9;
    }
    summary_.period_s = static_cast<double>(period_ns_) * 1e-9;
    summary_.realtime = rt.final_report();
    if (summary_.realtime.demoted)
      spdlog::error(
          "real-time (simulation thread): demoted to SCHED_OTHER by RLIMIT_RTTIME (ran {} us "
          "without blocking: the scene cannot keep its rate)",
          summary_.realtime.rttime.soft_us);
  }

  // Simulation thread; a seat changes at most a few times a session, so logging here (spdlog is
  // synchronous) costs nothing that matters.
  void log_seat_event(int seat, session::SeatEvent event, const session::SeatState& s) {
    switch (event) {
      case session::SeatEvent::kNone:
        return;
      case session::SeatEvent::kJoined:
        spdlog::info("seat {}: client {:016x} joined; its tool enters the scene", seat,
                     s.command.client_id);
        return;
      case session::SeatEvent::kLeft:
        spdlog::warn("seat {}: no command for {} ms (client {:016x} gone): tool withdrawn", seat,
                     transport::kCommandLeaseMs, s.command.client_id);
        return;
      case session::SeatEvent::kDriverChanged:
        spdlog::info("seat {}: now driven by client {:016x}", seat, s.command.client_id);
        return;
    }
  }

  // Simulation thread: a keyframe per object when one is due (it also replaces that step's
  // delta), else a delta when one is due.
  void publish_meshes(uint64_t step, v1::MeshDelta& delta) {
    const double rate = scene_.timing().server_rate_hz();
    bool keyframe = false, mesh = false;
    if (next_keyframe_step_ && step >= next_keyframe_step_) {
      keyframe = true;
      while (next_keyframe_step_ <= step)
        next_keyframe_step_ = event_step(++keyframes_, rate, keyframe_hz_);
    }
    if (next_mesh_step_ && step >= next_mesh_step_) {
      mesh = true;
      while (next_mesh_step_ <= step) next_mesh_step_ = event_step(++mesh_events_, rate, mesh_hz_);
    }
    if (!keyframe && !mesh) return;
    for (auto& m : meshes_) {
      flatten(sim_.tissue(), m.body, m.positions);
      publish_mesh(m, step, keyframe, delta);
    }
  }

  void publish_mesh(MeshStream& m, uint64_t step, bool keyframe, v1::MeshDelta& delta) {
    // A displacement too large for a delta also falls back to a keyframe (resynchronises).
    if (!keyframe && m.encoder.encode(step, m.positions, delta)) {
      if (delta_writer_.write(m.id, step, delta) == transport::WriteStatus::kOk) {
        ++summary_.mesh_deltas_sent;
        summary_.mesh_delta_bytes += delta.ByteSizeLong();
        m.last_step = step;
      } else {
        ++summary_.write_failures;
      }
      return;
    }
    transport::make_keyframe(m.id, sim_.tissue().model.body_name(m.body), step, m.positions,
                             keyframe_);
    m.encoder.reset(keyframe_);
    if (keyframe_writer_.write(m.id, step, keyframe_) == transport::WriteStatus::kOk) {
      ++summary_.mesh_keyframes_sent;
      summary_.mesh_keyframe_bytes += keyframe_.ByteSizeLong();
      m.last_step = step;
    } else {
      ++summary_.write_failures;
    }
  }

  // Main thread after the simulation thread ended: a last KEYFRAME at `step` for every object,
  // and the exact final positions for the summary. A keyframe, not a delta: a receiver that lost
  // a delta the 16-deep reliable history could no longer repair (heavy loss, as in
  // tests/faults/lossy_network_test.cc) is out of sync until the next keyframe, and after the
  // last step there is no next one; the keyframe resynchronises every receiver to the final
  // state, late joiners included (transient-local).
  void publish_final_meshes(uint64_t step) {
    v1::MeshDelta delta;
    for (auto& m : meshes_) {
      flatten(sim_.tissue(), m.body, m.positions);
      publish_mesh(m, step, true, delta);
      summary_.final_meshes.push_back(
          {m.id, std::string(sim_.tissue().model.body_name(m.body)), m.last_step, m.positions});
    }
    summary_.final_mesh_step = step;
  }

  loop::Simulation& sim_;
  const v1::Scene& scene_;
  NetworkedServerOptions options_;
  transport::Domain domain_;
  transport::Participant participant_;
  int seats_;
  SeatInbox inbox_;  // before commands_: its callback fills the inbox
  // The session core (server/session/session.h); the simulation thread's while it runs.
  session::Session session_{
      sim_, scene_, {.lease_ns = int64_t{transport::kCommandLeaseMs} * 1'000'000}};
  std::unique_ptr<std::atomic<uint64_t>[]> seat_clients_;  // sim thread -> status thread
  transport::Reader<v1::ToolCommand> commands_;
  transport::Writer<v1::Feedback> feedback_writer_;
  transport::Writer<v1::SessionStatus> status_writer_;
  transport::Writer<v1::MeshKeyframe> keyframe_writer_;  // start: main thread; then sim thread
  transport::Writer<v1::MeshDelta> delta_writer_;
  v1::SessionStatus status_;
  uint64_t status_seq_ = 0;
  // The last second's figures (main thread), carried by SessionStatus.
  struct {
    double rate_hz = 0, step_us_mean = 0, step_us_max = 0;
  } report_;
  double injected_delay_s_ = 0;  // per round trip, from options.impairment
  int64_t period_ns_ = 0;
  double mesh_hz_ = 0, keyframe_hz_ = 0;
  uint64_t next_mesh_step_ = 0, next_keyframe_step_ = 0;  // 0: that stream is off
  uint64_t mesh_events_ = 1, keyframes_ = 1;              // index of the next event
  v1::MeshKeyframe keyframe_;  // reused: a keyframe's buffers are allocated once
  std::vector<MeshStream> meshes_;
  stats::LogHistogram step_us_;      // the whole session, in fixed memory
  stats::LogHistogram step_cpu_us_;  // the same steps in thread CPU time (wall - CPU: waiting)
  NetworkedServerSummary summary_;   // sim thread while running, then the caller
  LiveCounters live_;
  std::atomic<bool> stop_{false};
};

}  // namespace

NetworkedServerSummary run_networked(loop::Simulation& sim, const v1::Scene& scene,
                                     const NetworkedServerOptions& options,
                                     const sigset_t& signals) {
  Server server(sim, scene, options);
  return server.run(signals);
}

}  // namespace hvss::network
