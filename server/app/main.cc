// hvss-server: loads a scene and runs the hybrid collision response on it.
//   --describe            print the scene's objects as JSON and exit
//   --offline             run against a scripted tool path with no network
//   (default)             networked: the simulation at the scene's rate driven by the seats'
//                         ToolCommands over DDS (server/network/networked_server.h), on
//                         --domain / --session, for --duration s or until SIGINT/SIGTERM

#include "common/cli/command_line.h"
#include "common/cli/json_file.h"
#include "common/netsim/netsim_flags.h"
#include "common/realtime/realtime.h"
#include "common/scene/method_names.h"
#include "common/scene/scene_loader.h"
#include "common/scene/scene_meshes.h"
#include "common/transport/security_config.h"
#include "server/deformation/make_deformation.h"
#include "server/loop/press_path.h"
#include "server/loop/simulation.h"
#include "server/loop/trajectory.h"
#include "server/network/networked_server.h"
#include "server/scene/tissue_scene.h"
#include "server/session/offline_run.h"

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include <csignal>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>

namespace {

nlohmann::json describe(const hvss::scene::SceneMeshes& meshes) {
  nlohmann::json objects = nlohmann::json::array();
  auto add = [&](const hvss::scene::MeshedObject& o) {
    objects.push_back({{"name", o.name},
                       {"points", o.mesh.points.size()},
                       {"tetrahedra", o.mesh.tets.size()},
                       {"surface_triangles", o.surface.triangles.size()}});
  };
  for (const auto& o : meshes.objects) add(o);
  add(meshes.tool);
  return {{"objects", objects}};
}

// The tissue solver over a run (server/tissue/solver_options.h): the deadline per tissue sub-step,
// the sub-steps integrated, their CG products, how many hit the deadline and the largest relative
// residual one of those left.
nlohmann::json solver_json(const hvss::tissue::MassPointModel& model, double budget_s) {
  const hvss::tissue::SolverTotals& t = model.solver_totals();
  return {{"step_budget_us", 1e6 * budget_s},
          {"tissue_steps", t.steps},
          {"cg_iterations", t.cg_iterations},
          {"budget_hits", t.budget_hits},
          {"worst_residual_left", t.worst_residual_left}};
}

// The networked mode. SIGINT/SIGTERM are blocked here, before the first DDS thread exists, so
// every thread inherits the mask and the signals wait for run_networked's sigtimedwait instead of
// killing the process: a signal ends the run cleanly with a summary and exit code 0.
int run_networked(const hvss::v1::Scene& scene, const hvss::scene::SceneMeshes& meshes,
                  const hvss::network::NetworkedServerOptions& options, int seats,
                  const std::string& summary_file, const std::string& final_mesh_file) {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  auto tissue = hvss::scene::build_tissue_scene(scene, meshes);
  hvss::scene::apply_step_budget(tissue, scene, true);
  hvss::loop::Simulation sim(scene, std::move(tissue), seats);
  const auto s = hvss::network::run_networked(sim, scene, options, signals);
  spdlog::info(
      "{} steps in {:.2f} s ({:.1f} Hz of {} Hz), step median {:.0f} us p99 {:.0f} us, {} "
      "overruns, {} commands (seat 0 last seq {}), {} feedback sent, peak force {:.3f} N",
      s.steps, s.elapsed_s, s.rate_hz, scene.timing().server_rate_hz(), s.step_us_median,
      s.step_us_p99, s.overruns, s.commands_received, s.last_command_seq, s.feedback_sent,
      s.peak_force_n);
  nlohmann::json seat_list = nlohmann::json::array();
  for (const auto& seat : s.seats) {
    if (seat.commands > 0) {
      spdlog::info("seat {}: {} commands, joined {}x, left {}x, {} driver changes", seat.seat,
                   seat.commands, seat.joins, seat.leaves, seat.driver_changes);
    }
    seat_list.push_back({{"seat", seat.seat},
                         {"commands", seat.commands},
                         {"joins", seat.joins},
                         {"leaves", seat.leaves},
                         {"driver_changes", seat.driver_changes},
                         {"present_steps", seat.present_steps},
                         {"last_command_seq", seat.last_command_seq}});
  }
  if (!summary_file.empty()) {
    hvss::cli::write_json(
        summary_file,
        {{"mode", "networked"},
         {"domain", options.domain},
         {"session", options.session},
         {"steps", s.steps},
         {"elapsed_s", s.elapsed_s},
         {"rate_hz", s.rate_hz},
         {"configured_rate_hz", scene.timing().server_rate_hz()},
         {"step_us",
          {{"median", s.step_us_median}, {"p99", s.step_us_p99}, {"max", s.step_us_max}}},
         {"step_cpu_us",
          {{"median", s.step_cpu_us_median},
           {"p99", s.step_cpu_us_p99},
           {"max", s.step_cpu_us_max}}},
         {"overruns", s.overruns},
         {"cpu_bound_overruns", s.cpu_bound_overruns},
         {"schedule",
          {{"period_s", s.period_s},
           {"periods", s.periods},
           {"skipped_periods", s.skipped_periods},
           {"elapsed_s", s.schedule_elapsed_s}}},
         {"commands_received", s.commands_received},
         {"last_command_seq", s.last_command_seq},
         {"seats", seat_list},
         {"feedback_sent", s.feedback_sent},
         {"write_failures", s.write_failures},
         {"mesh_keyframes_sent", s.mesh_keyframes_sent},
         {"mesh_deltas_sent", s.mesh_deltas_sent},
         {"mesh_keyframe_bytes", s.mesh_keyframe_bytes},
         {"mesh_delta_bytes", s.mesh_delta_bytes},
         {"final_mesh_step", s.final_mesh_step},
         {"contact_steps", s.contact_steps},
         {"local_model",
          {{"steps", s.model_steps},
           {"normal_stiffness_n_per_m",
            {{"mean", s.model_normal_stiffness_mean}, {"max", s.model_normal_stiffness_max}}}}},
         {"peak_force_n", s.peak_force_n},
         {"non_finite_steps", s.non_finite_steps},
         {"guarded_steps", s.guarded_steps},
         {"force_limited_steps", s.force_limited_steps},
         {"solver", solver_json(sim.tissue().model, hvss::scene::step_budget_s(scene, true))},
         {"dropped", s.dropped},
         {"stopped_by_signal", s.stopped_by_signal},
         {"realtime", hvss::realtime::report_json(s.realtime)}});
  }
  if (!final_mesh_file.empty()) {
    // Exact (double) positions at the step of each object's last mesh message, for checking a
    // receiver's reconstruction against the codec's bound (tests/integration/mesh_sync_test.cc).
    nlohmann::json objects = nlohmann::json::array();
    for (const auto& m : s.final_meshes) {
      objects.push_back(
          {{"id", m.object_id}, {"name", m.object}, {"step", m.step}, {"positions", m.positions}});
    }
    hvss::cli::write_json(final_mesh_file, {{"step", s.final_mesh_step},
                                            {"error_bound_m", s.mesh_error_bound_m},
                                            {"objects", objects}});
  }
  return s.non_finite_steps == 0 ? 0 : 3;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hvss-server: the hybrid collision response on a scene (Li, Gu, Zhang et al.)",
               "hvss-server"};
  std::string scene_file, trajectory = "press_tumour", trace_file, summary_file, log_level = "info";
  std::string deformation, force, final_mesh_file, security_dir;
  bool describe_only = false, offline = false;
  int max_seats = 4;
  std::optional<double> budget_fraction;
  hvss::network::NetworkedServerOptions net;
  app.add_option("--scene", scene_file, "Scene file (protobuf text format)")->required();
  app.add_flag("--describe", describe_only, "Print the scene's objects as JSON on stdout and exit");
  app.add_flag("--offline", offline, "Run against a scripted tool path, no network");
  app.add_option("--trajectory", trajectory,
                 "Built-in path name (press_tumour) or a CSV file t,x,y,z (s, m)")
      ->capture_default_str();
  app.add_option("--trace", trace_file,
                 "Offline: write one row per server step: CSV for a *.csv name, else durable "
                 "records (hvss-trace check / csv)");
  app.add_option("--summary-json", summary_file, "Write a JSON summary of the run");
  app.add_option("--step-budget-fraction", budget_fraction,
                 "Override the scene's solver.step_budget_fraction: the share of the server period "
                 "the tissue may take before CG stops and carries the rest (0: no deadline)")
      ->check(CLI::Range(0.0, 0.999));
  app.add_option("--deformation", deformation, "Override the scene's deformation method")
      ->check(CLI::IsMember(hvss::scene::deformation_methods()));
  app.add_option("--force", force, "Override the scene's force-feedback method")
      ->check(CLI::IsMember(hvss::scene::force_methods()));
  app.add_option("--domain", net.domain, "Networked: DDS domain id")->capture_default_str();
  app.add_option("--session", net.session, "Networked: session name (the DDS partition)")
      ->capture_default_str();
  app.add_option("--duration", net.duration_s, "Networked: run time, s (0: until SIGINT/SIGTERM)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--mesh-rate", net.mesh_rate_hz,
                 "Networked: MeshDelta rate, Hz (0: keyframes only)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--keyframe-interval", net.keyframe_interval_s,
                 "Networked: seconds between MeshKeyframes (0: only at start)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--max-seats", max_seats,
                 "Networked: seats 0..N-1, one tool each (a seat's tool is in the scene while its "
                 "client sends commands)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app.add_option("--final-mesh", final_mesh_file,
                 "Networked: write the exact final positions of every object (JSON) at the end");
  app.add_option("--security", security_dir,
                 "Networked: DDS Security with this folder's certificates and signed documents "
                 "(docs/SECURITY.md)");
  hvss::netsim::NetsimFlags netsim_flags;
  hvss::netsim::add_netsim_flags(app, netsim_flags, {"both", "in", "out"});
  hvss::realtime::add_realtime_flags(app, net.realtime, hvss::realtime::kSimulationPriority,
                                     "networked simulation thread");
  hvss::cli::add_log_level(app, log_level);
  if (auto code = hvss::cli::parse(app, argc, argv, log_level)) return *code;
  if (netsim_flags.given && (offline || describe_only)) {
    spdlog::error("--net-* (latency injection) is for the networked mode");
    return hvss::cli::kUsageError;
  }

  try {
    if (!security_dir.empty())
      net.dds.extra_xml = hvss::transport::security_config_xml(security_dir);
    net.impairment = hvss::netsim::to_impairment(netsim_flags);
    if (net.impairment.any())
      spdlog::warn("latency injection (degraded link, docs/LATENCY.md): {}",
                   hvss::netsim::describe(net.impairment));
    auto scene = hvss::scene::load_scene(scene_file);
    hvss::scene::override_methods(scene, deformation, force);
    if (budget_fraction) scene.mutable_solver()->set_step_budget_fraction(*budget_fraction);
    const auto meshes = hvss::scene::load_scene_meshes(scene);
    if (describe_only) {
      std::cout << describe(meshes).dump() << '\n';
      return 0;
    }
    if (!offline) {
      return run_networked(scene, meshes, net, max_seats, summary_file, final_mesh_file);
    }
    auto tissue = hvss::scene::build_tissue_scene(scene, meshes);
    const auto path = trajectory == "press_tumour" ? hvss::loop::press_tumour_path(tissue)
                                                   : hvss::loop::load_trajectory(trajectory);
    hvss::loop::Simulation sim(scene, std::move(tissue));
    spdlog::info("offline run: {} s at {} Hz, deformation {}, force {}", path.duration(),
                 scene.timing().server_rate_hz(), sim.deformation_name(), sim.force_name());
    std::optional<hvss::trace::TraceOutput> trace;
    if (!trace_file.empty()) trace.emplace(trace_file, hvss::session::offline_trace_schema());
    const auto s = hvss::session::run_offline(
        sim, scene, path,
        trace ? hvss::session::trace_steps(*trace) : hvss::session::StepObserver{});
    if (trace) trace->flush();
    spdlog::info(
        "{} steps, {:.0f} sim ms in {:.0f} CPU ms (x{:.2f} real time), step median {:.0f} us "
        "p99 {:.0f} us, peak force {:.3f} N, max penetration {:.2f} mm, {:.2f} CG iterations per "
        "step, {} steps hit the step budget",
        s.steps, s.sim_ms, s.cpu_ms, s.realtime_factor, s.step_us_median, s.step_us_p99,
        s.peak_force_n, 1e3 * s.max_penetration_m, s.cg_iterations_mean, s.budget_hit_steps);
    if (!summary_file.empty()) {
      nlohmann::json solver =
          solver_json(sim.tissue().model, hvss::scene::step_budget_s(scene, false));
      solver["budget_hit_steps"] = s.budget_hit_steps;
      solver["cg_iterations_per_step"] = s.cg_iterations_mean;
      hvss::cli::write_json(summary_file,
                            {{"sim_ms", s.sim_ms},
                             {"cpu_ms", s.cpu_ms},
                             {"realtime_factor", s.realtime_factor},
                             {"step_us", {{"median", s.step_us_median}, {"p99", s.step_us_p99}}},
                             {"step_cpu_us",
                              {{"median", s.step_cpu_us_median}, {"p99", s.step_cpu_us_p99}}},
                             {"contact_steps", s.contact_steps},
                             {"contact_step_cpu_us",
                              {{"median", s.contact_step_cpu_us_median},
                               {"p99", s.contact_step_cpu_us_p99}}},
                             {"steps", s.steps},
                             {"deformation", sim.deformation_name()},
                             {"force", sim.force_name()},
                             {"peak_force_n", s.peak_force_n},
                             {"max_penetration_m", s.max_penetration_m},
                             {"non_finite_steps", s.non_finite_steps},
                             {"guarded_steps", s.guarded_steps},
                             {"force_limited_steps", s.force_limited_steps},
                             {"solver", solver}});
    }
    return s.non_finite_steps == 0 ? 0 : 3;
  } catch (const hvss::deformation::NotImplemented& e) {
    spdlog::error("{}", e.what());
    return 1;
  } catch (const std::exception& e) {
    spdlog::error("{}", security_dir.empty() ? std::string(e.what())
                                             : hvss::transport::security_refusal(e.what()));
    return 1;
  }
}
