// hvss-client: the client's 1 kHz servo loop on a haptic device.
//   --device sim|replay|openhaptics   back-end (sim: a simulated PHANToM Desktop held by a
//                                     simulated hand following a built-in press-and-stroke path)
//   --local-model none|floor          what is rendered while there is no server
//   --server --scene FILE [--domain N] [--session NAME]
//                                     networked (opt-in, so the standalone runs and tests stay as
//                                     they were): ToolCommands go to an hvss-server and its
//                                     Feedback (with the local contact model) comes back, through
//                                     client/network/client_network.h. With --device sim the hand
//                                     follows the scene's press_tumour path (common/scene/
//                                     press_path.h, the same path the server's offline run uses);
//                                     --repeat plays it over and over (scene::closed_loop).
//   --mesh, --mesh-out FILE           networked: also rebuild the server's meshes from its
//                                     keyframes and deltas (client/network/mesh_receiver.h) and
//                                     report the receiver's counts in the summary; --mesh-out
//                                     writes the reconstruction at the end, after waiting up to
//                                     --mesh-wait s for the server's final mesh step.
//   --rt-priority N, --cpu N          the servo thread's SCHED_FIFO priority (default
//                                     realtime::kServoPriority; 0: off) with memory locked, and
//                                     its CPU (common/realtime/realtime.h); refused where the
//                                     process may not, said once, and the loop runs as a normal
//                                     thread. Never with --virtual-clock (that loop never sleeps).
// Frames: with --server, device coordinates ARE scene coordinates (m); the scene's tool start
// (25, 5, 32) mm lies inside the PHANToM Desktop's workspace. A device-to-scene transform (offset,
// scale, rotation) is future work.
// SIGINT/SIGTERM end the run early and cleanly (summary written, exit code 0).

#include "client/device/make_device.h"
#include "client/device/replay_device.h"
#include "client/network/client_network.h"
#include "client/network/mesh_json.h"
#include "client/network/mesh_receiver.h"
#include "client/render/local_contact_model.h"
#include "client/servo/servo_loop.h"
#include "client/servo/trace_writer.h"
#include "common/cli/command_line.h"
#include "common/cli/json_file.h"
#include "common/cli/signal_stop.h"
#include "common/netsim/netsim_flags.h"
#include "common/realtime/realtime.h"
#include "common/scene/press_path.h"
#include "common/scene/scene_loader.h"
#include "common/scene/scene_meshes.h"
#include "common/transport/security_config.h"

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <fstream>
#include <memory>
#include <optional>
#include <thread>

namespace {

// Floor of the built-in local model: the plane y = -20 mm (device frame, y up), K = 1.5 N/mm,
// inside the PHANToM Desktop's rated stiffness on every axis (1.48 N/mm is z; this is y: 2.35).
constexpr double kFloorY = -0.020;
constexpr double kFloorStiffness = 1500.0;

// Minimum-jerk blend 0 -> 1 over s in [0, 1].
double min_jerk(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10 - 15 * s + 6 * s * s);
}

// A 5 s press-and-stroke path, repeated: down 30 mm (10 mm below the floor), stroke 20 mm in x
// and back, up again, rest.
Eigen::Vector3d press_and_stroke(double t) {
  const double u = std::fmod(t, 5.0);
  const double down = min_jerk(u / 1.0) - min_jerk((u - 3.5) / 1.0);
  const double stroke = min_jerk((u - 1.25) / 1.0) - min_jerk((u - 2.25) / 1.0);
  return {0.020 * stroke, -0.030 * down, 0.0};
}

// The scene's press_tumour path, from its meshes (the server's offline run follows the same).
hvss::scene::Trajectory scene_path(const hvss::v1::Scene& scene) {
  return hvss::scene::press_tumour_path(scene, hvss::scene::load_scene_meshes(scene));
}

struct NetworkStopper {
  hvss::client::ClientNetwork* network;
  ~NetworkStopper() {
    if (network) network->stop();
  }
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "hvss-client: the 1 kHz haptic servo loop (device, local model, map, smooth, safety)",
      "hvss-client"};
  std::string device_name = "sim", trace_file, summary_file, replay_file, log_level = "info";
  std::string local_model = "none";
  double duration = 5.0;
  bool virtual_clock = false, no_map = false, server = false;
  std::string scene_file, mesh_out, security_dir;
  hvss::client::ClientNetworkOptions net;
  double wait_server = 10.0, mesh_wait = 5.0;
  bool mesh = false, no_guard = false, repeat = false;
  std::vector<double> path_offset{0, 0, 0};
  app.add_option("--device", device_name, "Device back-end")
      ->check(CLI::IsMember(hvss::device::device_names()))
      ->capture_default_str();
  app.add_option("--duration", duration, "Run time, s")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--replay-file", replay_file, "Trace CSV for --device replay");
  app.add_option("--local-model", local_model,
                 "Local contact model with no server: none, or floor (plane y = -20 mm, 1.5 N/mm)")
      ->check(CLI::IsMember({"none", "floor"}))
      ->capture_default_str();
  app.add_flag("--no-map", no_map, "Send forces unscaled (skip the map step, Eq. 1)");
  app.add_flag("--virtual-clock", virtual_clock,
               "Step deterministically with no sleeping (as fast as the CPU goes)");
  app.add_option("--trace", trace_file,
                 "Write one row per servo tick: CSV for a *.csv name, else durable records "
                 "(hvss-trace check / csv)");
  app.add_option("--summary-json", summary_file, "Write a JSON summary of the run");
  app.add_flag("--server", server, "Networked: talk to an hvss-server over DDS");
  app.add_option("--scene", scene_file,
                 "Networked with --device sim: the scene whose press_tumour path the hand follows");
  app.add_option("--domain", net.domain, "Networked: DDS domain id")->capture_default_str();
  app.add_option("--session", net.session, "Networked: session name (the DDS partition)")
      ->capture_default_str();
  app.add_option("--seat", net.seat, "Networked: the seat (tool) this client drives")
      ->check(CLI::Range(0, 63))
      ->capture_default_str();
  app.add_option("--strength", net.ownership_strength,
                 "Networked: ownership strength; a higher one takes the seat over from a "
                 "driving client (instructor), which gets it back when this one stops")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--path-offset", path_offset,
                 "Networked with --device sim: shift the hand's path by dx dy dz (m), e.g. for a "
                 "second seat pressing elsewhere")
      ->expected(3);
  app.add_option("--wait-server", wait_server,
                 "Networked: wait up to this long (s) for the server before starting")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_flag("--mesh", mesh, "Networked: rebuild the server's meshes and report the counts");
  app.add_option("--mesh-out", mesh_out,
                 "Networked: write the rebuilt meshes (JSON) at the end (implies --mesh)");
  app.add_option("--mesh-wait", mesh_wait,
                 "With --mesh-out: wait up to this long (s) for the server's final mesh step")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_flag("--repeat", repeat,
               "Networked with --device sim: the press_tumour path over and over (back to the "
               "start in 1 s after each pass; soak and fault tests)");
  app.add_flag("--no-guard", no_guard,
               "Networked: no feedback watchdog and passivity guard (docs/LATENCY.md; on by default "
               "with --server)");
  app.add_option("--security", security_dir,
                 "Networked: DDS Security with this folder's certificates and signed documents "
                 "(docs/SECURITY.md)");
  hvss::netsim::NetsimFlags netsim_flags;
  hvss::netsim::add_netsim_flags(app, netsim_flags, {"both", "in", "out"});
  hvss::realtime::Request realtime{.rttime = hvss::realtime::kServoRttime};
  hvss::realtime::add_realtime_flags(app, realtime, hvss::realtime::kServoPriority, "servo thread");
  hvss::cli::add_log_level(app, log_level);
  if (auto code = hvss::cli::parse(app, argc, argv, log_level)) return *code;
  if (!mesh_out.empty()) mesh = true;
  if (netsim_flags.given && !server) {
    spdlog::error("--net-* (latency injection) needs --server");
    return hvss::cli::kUsageError;
  }
  if (mesh && !server) {
    spdlog::error("--mesh / --mesh-out need --server");
    return hvss::cli::kUsageError;
  }
  if (server && device_name == "sim" && scene_file.empty()) {
    spdlog::error(
        "--server --device sim needs --scene FILE (the hand follows its press_tumour path)");
    return hvss::cli::kUsageError;
  }
  if (repeat && !(server && device_name == "sim")) {
    spdlog::error("--repeat is for --server --device sim (it repeats the scene's path)");
    return hvss::cli::kUsageError;
  }
  if (server && local_model != "none") {
    spdlog::error("--local-model is for runs without --server (the server sends the model)");
    return hvss::cli::kUsageError;
  }

  std::atomic<bool> stop{false};
  const hvss::cli::SignalStop signal_stop(stop);  // first: before any DDS or writer thread exists

  try {
    // Read once: its rate sets the watchdog's period, its meshes the hand's path.
    std::optional<hvss::v1::Scene> scene;
    if (!scene_file.empty()) scene = hvss::scene::load_scene(scene_file);
    hvss::servo::ServoConfig config;
    config.map_enabled = !no_map;
    // Over a network the feedback can be late or stop: fade it out instead of holding it, and keep
    // the device port passive (client/servo/feedback_watchdog.h, passivity_controller.h).
    if (server && !no_guard) {
      config.watchdog_enabled = true;
      config.passivity_enabled = true;
      if (scene) config.watchdog.server_period_s = 1.0 / scene->timing().server_rate_hz();
    }
    hvss::device::DeviceOptions device_options;
    device_options.servo_period = 1.0 / config.rate_hz;
    device_options.target = press_and_stroke;
    device_options.replay_file = replay_file;
    if (server && scene) {
      const Eigen::Vector3d offset(path_offset[0], path_offset[1], path_offset[2]);
      if (!offset.allFinite()) {
        spdlog::error("--path-offset: not a finite vector");
        return hvss::cli::kUsageError;
      }
      auto waypoints = scene_path(*scene).waypoints();
      for (auto& w : waypoints) w.position += offset;
      hvss::scene::Trajectory path(std::move(waypoints));
      device_options.sim.initial_position = path.position(0);
      if (repeat) {
        device_options.target = [loop = hvss::scene::closed_loop(path, 1.0)](double t) {
          return hvss::scene::repeat_position(loop, t);
        };
      } else {
        device_options.target = [path = std::move(path)](double t) { return path.position(t); };
      }
    }
    auto device = hvss::device::make_device(device_name, device_options);

    if (!security_dir.empty())
      net.dds.extra_xml = hvss::transport::security_config_xml(security_dir);
    std::unique_ptr<hvss::client::ClientNetwork> network;
    std::unique_ptr<hvss::client::MeshSubscriber> meshes;
    if (server) {
      net.impairment = hvss::netsim::to_impairment(netsim_flags);
      if (net.impairment.any())
        spdlog::warn("latency injection (degraded link, docs/LATENCY.md): {}",
                     hvss::netsim::describe(net.impairment));
      network = std::make_unique<hvss::client::ClientNetwork>(net);
      // Before waiting for the server: its transient-local keyframes arrive during the wait.
      if (mesh) meshes = std::make_unique<hvss::client::MeshSubscriber>(network->participant());
      spdlog::info("networked: domain {} session '{}' seat {}, waiting up to {} s for the server",
                   net.domain, net.session, net.seat, wait_server);
      // In short slices, so SIGINT/SIGTERM during the wait ends the run promptly.
      const auto until = std::chrono::steady_clock::now() +
                         std::chrono::milliseconds(std::llround(wait_server * 1e3));
      bool matched = false;
      while (!matched && !stop.load() && std::chrono::steady_clock::now() < until) {
        matched = network->wait_for_server(std::chrono::milliseconds(100));
      }
      if (!matched && !stop.load()) {
        spdlog::warn("no server matched after {} s: running anyway (no force until one answers)",
                     wait_server);
      }
    } else {
      spdlog::warn(
          "no server (--server not given): the loop runs locally with local model '{}'{}",
          local_model,
          local_model == "floor" ? " (plane y = -20 mm, normal +y, K = 1.5 N/mm)" : " (no force)");
    }
    spdlog::info("device {}: {} s at {} Hz, {} clock, map {}", device->name(), duration,
                 config.rate_hz, virtual_clock ? "virtual" : "real-time (clock_nanosleep)",
                 no_map ? "off" : "on");

    hvss::servo::ServoLoop loop(*device, config, network.get());
    if (network) network->start(loop.feedback_input());
    // The network's listener writes into the loop's feedback buffer: stop it before the loop goes,
    // on every path out of this scope.
    const NetworkStopper network_stopper{network.get()};
    if (local_model == "floor") {
      hvss::servo::Feedback fb;
      fb.seq = 1;
      fb.receive_time_ns = virtual_clock ? 0 : hvss::servo::monotonic_ns();
      fb.model = hvss::render::plane_model({0, kFloorY, 0}, {0, 1, 0}, kFloorStiffness);
      loop.feedback_input().publish(fb);
    }

    const auto planned = static_cast<std::size_t>(std::llround(duration * config.rate_hz));
    std::optional<hvss::servo::TraceWriter> trace;
    if (!trace_file.empty())
      // A virtual clock runs far faster than the writer drains: hold every row then.
      trace.emplace(trace_file, virtual_clock ? planned + 1 : std::size_t{2000});

    hvss::servo::RunOptions run_options;
    run_options.duration_s = duration;
    run_options.virtual_clock = virtual_clock;
    run_options.trace = trace ? &trace->ring() : nullptr;
    run_options.stop = &stop;
    // The servo thread is this one. Every other thread (DDS, trace writer, signals) exists by
    // now and stays normal; what the servo thread creates starts normal (SCHED_RESET_ON_FORK).
    if (virtual_clock && realtime.priority > 0) {
      spdlog::info("real-time: off with --virtual-clock (that loop never sleeps)");
      realtime.priority = 0;
    }
    const bool device_clock = device->own_clock() != nullptr && !virtual_clock;
    if (device_clock && (realtime.priority > 0 || realtime.cpu >= 0)) {
      spdlog::info(
          "real-time: the {} driver's own servo thread runs the tick; its scheduling is the "
          "driver's (--rt-priority and --cpu do not apply; the summary reports what it ran at)",
          device->name());
      realtime.priority = 0;
      realtime.cpu = -1;
    }
    std::optional<hvss::realtime::ScopedRealtime> rt;
    rt.emplace(realtime, "servo thread");
    spdlog::log(rt->report().refused.empty() ? spdlog::level::info : spdlog::level::warn, "{}",
                hvss::realtime::describe(rt->report()));
    const auto s = hvss::servo::run(loop, run_options);
    auto rt_report = rt->final_report();
    rt.reset();  // back to a normal thread for the rest
    if (s.device_clock) {
      rt_report.thread = "device driver thread";
      rt_report.policy = hvss::realtime::policy_name(s.tick_thread_policy);
      rt_report.priority = s.tick_thread_priority;
    }
    if (rt_report.demoted)
      spdlog::error(
          "real-time (servo thread): demoted to SCHED_OTHER by RLIMIT_RTTIME (ran {} us without "
          "blocking)",
          rt_report.rttime.soft_us);
    if (trace) {  // drain, flush and close before reporting
      trace->close();
      if (!trace->error().empty()) spdlog::error("trace: {}", trace->error());
      trace.reset();
    }
    std::optional<hvss::client::ClientNetworkStats> ns;
    if (network) {
      network->stop();
      ns = network->stats();
      spdlog::info(
          "network: {} commands sent ({} coalesced, {} dropped), {} feedback received ({} "
          "dropped), round trip median {:.0f} us p99 {:.0f} us max {:.0f} us ({} samples)",
          ns->commands_sent, ns->commands_coalesced, ns->commands_dropped, ns->feedback_received,
          ns->feedback_dropped, ns->round_trip_us_median, ns->round_trip_us_p99,
          ns->round_trip_us_max, ns->round_trips);
    }

    nlohmann::json mesh_json = nullptr;
    if (meshes) {
      // The servo loop is done: waiting here costs nothing but the process's exit time.
      const bool final_step =
          !mesh_out.empty() &&
          meshes->wait_for_final_step(std::chrono::milliseconds(std::llround(mesh_wait * 1e3)));
      const auto m = meshes->snapshot();
      mesh_json = hvss::client::mesh_stats_json(m, final_step);
      spdlog::info(
          "mesh: {} keyframes and {} deltas applied, {} deltas rejected, {} resyncs, server step "
          "{}{}",
          m.stats.keyframes_applied, m.stats.deltas_applied, m.stats.deltas_rejected_total(),
          m.stats.resyncs, m.server_step, final_step ? " (final)" : "");
      if (!mesh_out.empty()) {
        if (!final_step) spdlog::warn("mesh: the server's final mesh step was not reached");
        hvss::cli::write_json(mesh_out, hvss::client::mesh_positions_json(m, final_step));
      }
    }

    spdlog::info(
        "{} ticks, {} overruns, tick work median {:.1f} us p99 {:.1f} us max {:.1f} us, lateness "
        "median {:.1f} us p99 {:.1f} us, peak device force {:.3f} N, dropped trace rows {}",
        s.ticks, s.overruns, s.tick_work_us_median, s.tick_work_us_p99, s.tick_work_us_max,
        s.lateness_us_median, s.lateness_us_p99, s.peak_device_force_n, s.dropped_trace_rows);
    if (!summary_file.empty()) {
      nlohmann::json server_json = nullptr, round_trip = nullptr;
      if (ns) {
        server_json = {{"domain", net.domain},
                       {"session", net.session},
                       {"seat", net.seat},
                       {"scene", scene_file},
                       {"commands_sent", ns->commands_sent},
                       {"commands_coalesced", ns->commands_coalesced},
                       {"commands_dropped", ns->commands_dropped},
                       {"write_failures", ns->write_failures},
                       {"feedback_received", ns->feedback_received},
                       {"feedback_dropped", ns->feedback_dropped},
                       {"feedback_not_ours", ns->feedback_not_ours},
                       {"takeovers", ns->takeovers},
                       {"client_id", ns->client_id},
                       {"strength", net.ownership_strength}};
        round_trip = {{"median", ns->round_trip_us_median},
                      {"p99", ns->round_trip_us_p99},
                      {"max", ns->round_trip_us_max},
                      {"count", ns->round_trips}};
      }
      hvss::cli::write_json(summary_file,
                            {{"device", std::string(device->name())},
                             {"local_model", local_model},
                             {"server", server_json},
                             {"round_trip_us", round_trip},
                             {"mesh", mesh_json},
                             {"accepted_feedback", loop.accepted_feedback()},
                             {"stopped_early", stop.load()},
                             {"virtual_clock", virtual_clock},
                             {"ticks", s.ticks},
                             {"overruns", s.overruns},
                             {"tick_work_us",
                              {{"median", s.tick_work_us_median},
                               {"p99", s.tick_work_us_p99},
                               {"max", s.tick_work_us_max}}},
                             {"lateness_us",
                              {{"median", s.lateness_us_median},
                               {"p99", s.lateness_us_p99},
                               {"max", s.lateness_us_max}}},
                             {"peak_device_force_n", s.peak_device_force_n},
                             {"variance", {s.variance.x(), s.variance.y(), s.variance.z()}},
                             {"dropped_trace_rows", s.dropped_trace_rows},
                             {"rejected_feedback", loop.rejected_feedback()},
                             {"realtime", hvss::realtime::report_json(rt_report)}});
    }
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("{}", security_dir.empty() ? std::string(e.what())
                                             : hvss::transport::security_refusal(e.what()));
    return 1;
  }
}
