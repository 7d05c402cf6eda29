#include "bench/hvss_bench/sleep_region.h"

#include "bench/hvss_bench/haptic_replay.h"
#include "common/haptics/force_variance.h"
#include "common/scene/scene_loader.h"
#include "common/scene/scene_meshes.h"
#include "common/stats/percentile.h"
#include "common/stats/thread_cpu_time.h"
#include "server/loop/press_path.h"
#include "server/loop/simulation.h"
#include "server/loop/trajectory.h"
#include "server/scene/tissue_scene.h"
#include "server/tissue/solver_options.h"

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace hvss::bench {
namespace {

struct Trace {
  std::vector<Eigen::Vector3d> force;
  std::vector<double> time, step_us;
  std::vector<int> awake;
  std::vector<char> contact;
  int retries = 0, nodes = 0;
  double cpu_s = 0, sim_s = 0, period = 0;
};

void apply(const SleepSetting& s, v1::Scene& scene) {
  v1::Solver& solver = *scene.mutable_solver();
  solver.set_sleeping(s.sleeping);
  solver.set_sleep_velocity_m_s(s.velocity);
  solver.set_sleep_force_n(s.force);
  if (s.cg_tolerance_scale != 1) {
    const double base = solver.has_cg_tolerance() ? solver.cg_tolerance()
                                                  : tissue::ImplicitSolverOptions{}.cg_tolerance;
    solver.set_cg_tolerance(base * s.cg_tolerance_scale);
  }
}

// Press to depth d below the block's top (z = 0) and back, at x = y = 0.
loop::Trajectory block_press(double r, double d) {
  const auto at = [&](double z) { return Eigen::Vector3d(0, 0, z); };
  return loop::Trajectory({{0, at(r + 1e-3)},
                           {0.25, at(r - d)},
                           {0.5, at(r - d)},
                           {0.75, at(r + 1e-3)},
                           {1.0, at(r + 1e-3)}});
}

Trace run(const v1::Scene& scene, const loop::Trajectory* fixed_path) {
  auto tissue = scene::build_tissue_scene(scene, scene::load_scene_meshes(scene));
  const loop::Trajectory path = fixed_path ? *fixed_path : loop::press_tumour_path(tissue);
  Trace t;
  for (int i = 0; i < tissue.model.node_count(); ++i) t.nodes += tissue.model.is_fixed(i) ? 0 : 1;
  loop::Simulation sim(scene, std::move(tissue));
  t.period = sim.period();
  const long steps = std::lround(std::ceil(path.duration() / sim.period() - 1e-9));
  const double start = stats::thread_cpu_seconds();
  for (long i = 0; i < steps; ++i) {
    const double t0 = stats::thread_cpu_seconds();
    const auto r = sim.step(path.position(static_cast<double>(i + 1) * sim.period()));
    t.step_us.push_back(1e6 * (stats::thread_cpu_seconds() - t0));
    const auto& st = sim.tissue().model.last_step_stats();
    t.awake.push_back(st.asleep ? 0 : st.awake_nodes);
    t.retries += st.sleep_retries > 0 ? 1 : 0;
    t.force.push_back(r.force);
    t.time.push_back(r.time);
    t.contact.push_back(r.contact ? 1 : 0);
    if (!r.finite) throw std::runtime_error("hvss-bench sleep: the tissue state is not finite");
  }
  t.cpu_s = stats::thread_cpu_seconds() - start;
  t.sim_s = sim.time();
  return t;
}

// Eq. 2 of a server-rate signal on the 1 kHz zero-order-hold replay (as table3 does).
double eq2_z(const std::vector<Eigen::Vector3d>& f, int ticks_per_step) {
  std::vector<Eigen::Vector3d> replay;
  for (const auto& x : f) replay.insert(replay.end(), ticks_per_step, x);
  return haptics::force_variance(replay).z();
}

// The device force of a run after the 1 kHz replay with map + smooth (haptic_replay.h).
std::vector<Eigen::Vector3d> device_force(const Trace& t) {
  return replay_at_haptic_rate(t.time, t.force, t.period, t.sim_s, {}).smoothed;
}

SleepRunResult summarise(const std::string& scene, const std::string& setting, double radius,
                         const Trace& t, const Trace& off, int ticks_per_step) {
  SleepRunResult out;
  out.scene = scene;
  out.setting = setting;
  out.tool_radius = radius;
  out.nodes = t.nodes;
  std::vector<double> us;
  double awake = 0;
  for (std::size_t i = 0; i < t.step_us.size(); ++i) {
    if (!t.contact[i]) continue;
    us.push_back(t.step_us[i]);
    awake += t.awake[i];
    out.awake_max = std::max(out.awake_max, static_cast<double>(t.awake[i]));
  }
  out.awake_mean = us.empty() ? 0 : awake / static_cast<double>(us.size());
  out.step_us_median = stats::percentile(us, 0.5);
  out.step_us_p99 = stats::percentile(us, 0.99);
  out.cpu_s = t.cpu_s;
  out.realtime_factor = t.cpu_s > 0 ? t.sim_s / t.cpu_s : 0;
  std::vector<Eigen::Vector3d> error;
  double sum2 = 0;
  for (std::size_t i = 0; i < t.force.size(); ++i) {
    out.peak_force = std::max(out.peak_force, t.force[i].norm());
    error.push_back(t.force[i] - off.force[i]);
    out.force_error_max = std::max(out.force_error_max, error.back().norm());
    sum2 += error.back().squaredNorm();
  }
  out.force_error_rms =
      std::sqrt(sum2 / static_cast<double>(std::max<std::size_t>(1, error.size())));
  out.error_eq2_z = eq2_z(error, ticks_per_step);
  const auto device = device_force(t), device_off = device_force(off);
  std::vector<Eigen::Vector3d> device_error(device.size());
  for (std::size_t i = 0; i < device.size(); ++i) device_error[i] = device[i] - device_off[i];
  out.error_eq2_z_smoothed = haptics::force_variance(device_error).z();
  out.smoothing_level_z = haptics::force_variance(device_off).z();
  out.retries = t.retries;
  return out;
}

}  // namespace

std::vector<SleepRunResult> run_sleep_bench(const v1::Scene& block_scene,
                                            const v1::Scene& kidney_scene,
                                            const SleepOptions& options) {
  if (options.settings.empty() || options.settings.front().sleeping) {
    throw std::invalid_argument(
        "hvss-bench sleep: the first setting must be 'off' (the reference)");
  }
  std::vector<SleepRunResult> out;
  auto sweep = [&](v1::Scene scene, const std::string& name, double radius,
                   const loop::Trajectory* path) {
    const int ticks = static_cast<int>(std::lround(1000.0 / scene.timing().server_rate_hz()));
    Trace off;
    for (const SleepSetting& s : options.settings) {
      apply(s, scene);
      spdlog::info("sleep bench: {} r={} mm, {}", name, radius * 1e3, s.name);
      const Trace t = run(scene, path);
      if (&s == &options.settings.front()) off = t;  // the reference: sleeping off
      out.push_back(summarise(name, s.name, radius, t, off, ticks));
    }
  };
  if (options.block) {
    for (double r : options.radii) {
      v1::Scene scene = block_scene;
      scene.mutable_objects(0)->set_model(v1::MASS_POINT);
      scene.mutable_tool()->set_radius(r);
      scene.mutable_tool()->mutable_start()->set_z(r + 1e-3);
      scene.mutable_tool()->set_mesh_scale(scene.tool().mesh_scale() * r /
                                           block_scene.tool().radius());
      const loop::Trajectory path = block_press(r, options.depth_ratio * r);
      sweep(scene, "hertz_block", r, &path);
    }
  }
  if (options.kidney) sweep(kidney_scene, "kidney_tumor", kidney_scene.tool().radius(), nullptr);
  return out;
}

void write_sleep_csv(const std::string& file, const std::vector<SleepRunResult>& runs) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error("cannot write " + file);
  out << "scene,setting,tool_radius_m,free_nodes,awake_mean,awake_max,step_us_median,step_us_p99,"
         "cpu_s,realtime_factor,peak_force_n,force_error_max_n,force_error_rms_n,error_eq2_z_n2,"
         "error_eq2_z_smoothed_n2,smoothing_level_z_n2,retried_steps\n";
  for (const auto& r : runs) {
    out << r.scene << ',' << r.setting << ',' << r.tool_radius << ',' << r.nodes << ','
        << r.awake_mean << ',' << r.awake_max << ',' << r.step_us_median << ',' << r.step_us_p99
        << ',' << r.cpu_s << ',' << r.realtime_factor << ',' << r.peak_force << ','
        << r.force_error_max << ',' << r.force_error_rms << ',' << r.error_eq2_z << ','
        << r.error_eq2_z_smoothed << ',' << r.smoothing_level_z << ',' << r.retries << '\n';
  }
}

nlohmann::json to_json(const std::vector<SleepRunResult>& runs) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& r : runs) {
    out.push_back({{"scene", r.scene},
                   {"setting", r.setting},
                   {"tool_radius_m", r.tool_radius},
                   {"free_nodes", r.nodes},
                   {"awake_mean", r.awake_mean},
                   {"awake_max", r.awake_max},
                   {"step_us_median", r.step_us_median},
                   {"step_us_p99", r.step_us_p99},
                   {"cpu_s", r.cpu_s},
                   {"realtime_factor", r.realtime_factor},
                   {"peak_force_n", r.peak_force},
                   {"force_error_max_n", r.force_error_max},
                   {"force_error_rms_n", r.force_error_rms},
                   {"error_eq2_z_n2", r.error_eq2_z},
                   {"error_eq2_z_smoothed_n2", r.error_eq2_z_smoothed},
                   {"smoothing_level_z_n2", r.smoothing_level_z},
                   {"retried_steps", r.retries}});
  }
  return {{"runs", out}};
}

std::string format_sleep(const std::vector<SleepRunResult>& runs) {
  std::ostringstream s;
  s << "scene         setting    r(mm)  awake/free     step med/p99 (us)   RT    max|dF| (N)  "
       "Eq.2 dFz (N^2)  after map+smooth / level (N^2)\n";
  for (const auto& r : runs) {
    char line[256];
    std::snprintf(
        line, sizeof line,
        "%-13s %-10s %5.1f  %5.0f/%-6d  %9.0f / %-9.0f %5.2f  %10.2e  %10.2e     %10.2e / %.2e\n",
        r.scene.c_str(), r.setting.c_str(), r.tool_radius * 1e3, r.awake_mean, r.nodes,
        r.step_us_median, r.step_us_p99, r.realtime_factor, r.force_error_max, r.error_eq2_z,
        r.error_eq2_z_smoothed, r.smoothing_level_z);
    s << line;
  }
  return s.str();
}

Subcommand add_sleep_command(CLI::App& parent) {
  struct Options {
    std::string block_scene = std::string(HVSS_SOURCE_DIR) + "/scenes/hertz_block.pbtxt";
    std::string kidney_scene = std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor.pbtxt";
    SleepOptions sleep;
    std::string csv;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  auto* app = parent.add_subcommand(
      "sleep",
      "Region sleeping: step time against the disturbed region (Hertz block, tools of "
      "growing radius) and the force error it costs (also on the kidney scene)");
  app->add_option("--block-scene", o->block_scene, "The block scene")->capture_default_str();
  app->add_option("--scene", o->kidney_scene, "The kidney scene")->capture_default_str();
  app->add_option("--radii", o->sleep.radii, "Tool radii on the block, m")
      ->check(CLI::Range(1e-4, 0.04))
      ->capture_default_str();
  app->add_option("--depth-ratio", o->sleep.depth_ratio, "Press depth / tool radius")
      ->check(CLI::Range(0.001, 0.5))
      ->capture_default_str();
  app->add_flag("!--no-kidney", o->sleep.kidney, "Skip the kidney scene");
  app->add_flag("!--no-block", o->sleep.block, "Skip the Hertz block");
  app->add_flag("--json", o->json, "Print one JSON object {\"runs\":[...]}");
  app->add_option("--csv", o->csv, "Also write the runs as CSV to this file");
  app->fallthrough();
  return {app, [o] {
            const auto runs = run_sleep_bench(scene::load_scene(o->block_scene),
                                              scene::load_scene(o->kidney_scene), o->sleep);
            if (!o->csv.empty()) write_sleep_csv(o->csv, runs);
            std::cout << (o->json ? to_json(runs).dump() + "\n" : format_sleep(runs));
          }};
}

}  // namespace hvss::bench
