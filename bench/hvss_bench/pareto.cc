#include "bench/hvss_bench/pareto.h"

#include "bench/hvss_bench/parallel_runs.h"
#include "bench/hvss_bench/pareto_front.h"
#include "bench/hvss_bench/provenance.h"
#include "bench/hvss_bench/scene_run.h"
#include "bench/hvss_bench/scene_variant.h"
#include "common/haptics/force_variance.h"
#include "common/scene/method_names.h"
#include "common/scene/scene_loader.h"
#include "common/stats/percentile.h"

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

constexpr double kDeviceRateHz = 1000;  // the client's servo rate (Eq. 2 is rate dependent)

// Eq. 2 of the force as the device sees it: each server result held until the next (zero-order
// hold at the servo rate, no network), the same signal as table3's raw row.
Eigen::Vector3d device_rate_variance(const std::vector<loop::StepResult>& steps) {
  std::vector<Eigen::Vector3d> held;
  const double tick = 1.0 / kDeviceRateHz;
  const double end = steps.empty() ? 0 : steps.back().time;
  std::size_t k = 0;
  for (double t = tick; t <= end + 1e-12; t += tick) {
    while (k < steps.size() && steps[k].time <= t + 1e-12) ++k;
    held.push_back(k > 0 ? steps[k - 1].force : Eigen::Vector3d::Zero());
  }
  return haptics::force_variance(held);
}

std::string label(const ParetoCase& c) {
  return c.deformation + "+" + c.force + " " + c.model + " " + c.resolution + " bt" +
         std::to_string(c.backtracking_steps) + " " +
         std::to_string(std::lround(c.server_rate_hz)) + "Hz";
}

}  // namespace

bool ParetoCase::is_paper() const {
  return deformation == "contact_surface" && force == "insert_spring" && model == "mass_point" &&
         resolution == "1x" && backtracking_steps == 10 && server_rate_hz == 250;
}

std::vector<ParetoCase> pareto_cases(const ParetoSpec& s) {
  std::vector<ParetoCase> out;
  for (const auto& d : s.deformations)
    for (const auto& f : s.forces)
      for (const auto& m : s.models)
        for (const auto& r : s.resolutions)
          for (int b : s.backtracking)
            for (double hz : s.rates) out.push_back({d, f, m, r, b, hz});
  return out;
}

std::map<std::string, double> read_hertz_errors(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file + ": cannot read (hvss-bench hertz --json output)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw std::runtime_error(file + ": not JSON: " + e.what());
  }
  if (!j.contains("models") || !j["models"].is_object()) {
    throw std::runtime_error(file + ": no \"models\" object (expected hvss-bench hertz --json)");
  }
  std::map<std::string, double> out;
  for (const auto& [name, m] : j["models"].items()) {
    if (!m.contains("rel_error") || !m["rel_error"].is_number()) {
      throw std::runtime_error(file + ": models." + name + ".rel_error: missing or not a number");
    }
    out[name] = m["rel_error"].get<double>();
  }
  return out;
}

ParetoRun run_pareto_case(const v1::Scene& base, const ParetoCase& c,
                          const std::map<std::string, double>& hertz_errors) {
  SceneVariant v;
  v.resolution = c.resolution;
  v.model = scene::tissue_models().at(c.model);
  v.deformation = scene::deformation_methods().at(c.deformation);
  v.force = scene::force_methods().at(c.force);
  v.server_rate_hz = c.server_rate_hz;
  v.backtracking_steps = c.backtracking_steps;
  const TimedRun run = run_press_tumour_timed(apply_variant(base, v));
  ParetoRun out;
  out.c = c;
  out.nodes = run.nodes;
  out.tetrahedra = run.tetrahedra;
  out.steps = static_cast<long>(run.steps.size());
  out.step_us_median = stats::percentile(run.wall_us, 0.5);
  out.step_us_p99 = stats::percentile(run.wall_us, 0.99);
  out.cpu_us_median = stats::percentile(run.cpu_us, 0.5);
  out.cpu_us_p99 = stats::percentile(run.cpu_us, 0.99);
  double cpu = 0;
  for (double us : run.cpu_us) cpu += us;
  out.cpu_per_sim_s = 1e-6 * cpu / (static_cast<double>(run.steps.size()) * run.period);
  out.series.reserve(run.steps.size());
  for (const auto& r : run.steps) {
    out.series.push_back({r.time, r.force, r.penetration});
    out.peak_force_n = std::max(out.peak_force_n, r.force.norm());
    out.cg_iterations += r.cg_iterations;
    if (r.health != loop::StepHealth::kOk) ++out.guarded_steps;
    if (!r.finite) ++out.non_finite_steps;
  }
  out.variance = device_rate_variance(run.steps);
  const auto h = hertz_errors.find(c.model);
  out.hertz_error = h == hertz_errors.end() ? NAN : h->second;
  return out;
}

void measure_against(std::vector<ParetoRun>& runs, const Series& reference) {
  for (auto& r : runs) r.error = compare(r.series, reference);
  mark_front(runs);
}

void mark_front(std::vector<ParetoRun>& runs) {
  std::vector<std::pair<double, double>> points;
  for (const auto& r : runs) points.emplace_back(r.cpu_per_sim_s, r.error.force_relative);
  const auto on = pareto_front(points);
  for (std::size_t i = 0; i < runs.size(); ++i) runs[i].on_front = on[i];
}

std::vector<ParetoRun> run_pareto(const v1::Scene& scene, const std::vector<ParetoCase>& cases,
                                  const std::map<std::string, double>& hertz_errors, int jobs) {
  return run_parallel<ParetoRun>(cases, jobs, [&](const ParetoCase& c, std::size_t i) {
    auto r = run_pareto_case(scene, c, hertz_errors);
    spdlog::info("pareto {}/{}: {}: cpu {:.3f} s/s, step median {:.0f} us, peak {:.3f} N", i + 1,
                 cases.size(), label(c), r.cpu_per_sim_s, r.step_us_median, r.peak_force_n);
    return r;
  });
}

nlohmann::json to_json(const std::vector<ParetoRun>& runs) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& r : runs) {
    out.push_back({{"deformation", r.c.deformation},
                   {"force", r.c.force},
                   {"model", r.c.model},
                   {"resolution", r.c.resolution},
                   {"backtracking_steps", r.c.backtracking_steps},
                   {"server_rate_hz", r.c.server_rate_hz},
                   {"paper", r.c.is_paper()},
                   {"nodes", r.nodes},
                   {"tetrahedra", r.tetrahedra},
                   {"steps", r.steps},
                   {"step_us_median", r.step_us_median},
                   {"step_us_p99", r.step_us_p99},
                   {"cpu_us_median", r.cpu_us_median},
                   {"cpu_us_p99", r.cpu_us_p99},
                   {"cpu_per_sim_s", r.cpu_per_sim_s},
                   {"force_rms_error_n", r.error.force_rms_n},
                   {"force_relative_error", r.error.force_relative},
                   {"force_max_error_n", r.error.force_max_n},
                   {"penetration_max_m", r.error.penetration_max_m},
                   {"penetration_rms_m", r.error.penetration_rms_m},
                   {"variance_n2", {r.variance.x(), r.variance.y(), r.variance.z()}},
                   {"hertz_error", std::isfinite(r.hertz_error) ? nlohmann::json(r.hertz_error)
                                                                : nlohmann::json()},
                   {"peak_force_n", r.peak_force_n},
                   {"cg_iterations", r.cg_iterations},
                   {"guarded_steps", r.guarded_steps},
                   {"non_finite_steps", r.non_finite_steps},
                   {"on_front", r.on_front}});
  }
  return {{"runs", out}};
}

void write_pareto_csv(const std::string& file, const std::vector<ParetoRun>& runs) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error(file + ": cannot write");
  out << "deformation,force,model,resolution,backtracking_steps,server_rate_hz,paper,nodes,"
         "tetrahedra,steps,step_us_median,step_us_p99,cpu_us_median,cpu_us_p99,cpu_per_sim_s,"
         "force_rms_error_n,force_relative_error,force_max_error_n,penetration_max_m,"
         "penetration_rms_m,variance_x_n2,variance_y_n2,variance_z_n2,hertz_error,peak_force_n,"
         "cg_iterations,guarded_steps,non_finite_steps,on_front\n";
  out.precision(6);
  for (const auto& r : runs) {
    out << r.c.deformation << ',' << r.c.force << ',' << r.c.model << ',' << r.c.resolution << ','
        << r.c.backtracking_steps << ',' << r.c.server_rate_hz << ',' << (r.c.is_paper() ? 1 : 0)
        << ',' << r.nodes << ',' << r.tetrahedra << ',' << r.steps << ',' << r.step_us_median << ','
        << r.step_us_p99 << ',' << r.cpu_us_median << ',' << r.cpu_us_p99 << ',' << r.cpu_per_sim_s
        << ',' << r.error.force_rms_n << ',' << r.error.force_relative << ',' << r.error.force_max_n
        << ',' << r.error.penetration_max_m << ',' << r.error.penetration_rms_m << ','
        << r.variance.x() << ',' << r.variance.y() << ',' << r.variance.z() << ',';
    if (std::isfinite(r.hertz_error)) out << r.hertz_error;
    out << ',' << r.peak_force_n << ',' << r.cg_iterations << ',' << r.guarded_steps << ','
        << r.non_finite_steps << ',' << (r.on_front ? 1 : 0) << '\n';
  }
  if (!out) throw std::runtime_error(file + ": write failed");
}

std::string format_pareto(const std::vector<ParetoRun>& runs) {
  std::ostringstream out;
  out << "deformation+force                 model      res   bt  rate  cpu_s/s  med_us   p99_us  "
         "F_err   pen_mm  var_z_N2   front\n";
  for (const auto& r : runs) {
    char line[260];
    std::snprintf(
        line, sizeof line, "%-33s %-10s %-5s %3d %5.0f %8.3f %7.0f %8.0f %6.3f %7.3f %9.3g  %s%s\n",
        (r.c.deformation + "+" + r.c.force).c_str(), r.c.model.c_str(), r.c.resolution.c_str(),
        r.c.backtracking_steps, r.c.server_rate_hz, r.cpu_per_sim_s, r.step_us_median,
        r.step_us_p99, r.error.force_relative, 1e3 * r.error.penetration_max_m, r.variance.z(),
        r.on_front ? "*" : "", r.c.is_paper() ? " (paper)" : "");
    out << line;
  }
  return out.str();
}

Subcommand add_pareto_command(CLI::App& parent) {
  struct Options {
    std::string scene = std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor.pbtxt";
    std::string reference = std::string(HVSS_SOURCE_DIR) + "/docs/reference_press_tumour.csv";
    std::string hertz = std::string(HVSS_SOURCE_DIR) + "/docs/hertz.json";
    ParetoSpec spec;
    int jobs = 1;
    bool json = false;
    std::string csv;
  };
  auto o = std::make_shared<Options>();
  auto* app = parent.add_subcommand(
      "pareto",
      "Speed against accuracy: every combination of the axes below on press_tumour, step time "
      "against force error / penetration (converged reference), Eq. 2 variance, Hertz error");
  app->add_option("--scene", o->scene, "Scene file")->capture_default_str();
  app->add_option("--reference", o->reference,
                  "Reference series (hvss-bench reference --csv), read after the runs")
      ->capture_default_str();
  app->add_option("--hertz-json", o->hertz, "hvss-bench hertz --json output (Hertz error per tier)")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  std::vector<std::string> deformation_names, force_names;
  for (const auto& [n, _] : scene::deformation_methods()) deformation_names.push_back(n);
  for (const auto& [n, _] : scene::force_methods()) force_names.push_back(n);
  app->add_option("--deformations", o->spec.deformations, "Deformation methods")
      ->check(CLI::IsMember(deformation_names))
      ->capture_default_str();
  app->add_option("--forces", o->spec.forces, "Force-feedback methods")
      ->check(CLI::IsMember(force_names))
      ->capture_default_str();
  app->add_option("--models", o->spec.models, "Tissue tiers")
      ->check(CLI::IsMember({"mass_point", "fem"}))
      ->capture_default_str();
  app->add_option("--resolutions", o->spec.resolutions, "Mesh resolutions (scenes/meshes)")
      ->check(CLI::IsMember(kidney_resolutions()))
      ->capture_default_str();
  app->add_option("--backtracking", o->spec.backtracking, "Algorithm I bisection steps")
      ->check(CLI::Range(1, 60))
      ->capture_default_str();
  app->add_option("--rates", o->spec.rates, "Server rates (Hz; above the scene's: dt = period)")
      ->check(CLI::Range(250.0, 10000.0))
      ->capture_default_str();
  app->add_option("--jobs", o->jobs, "Runs in parallel (threads; they share the cores)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app->add_flag("--json", o->json, "Print one JSON object {\"runs\":[...]}");
  app->add_option("--csv", o->csv, "Also write the runs as CSV to this file");
  app->fallthrough();
  return {
      app, [o] {
        const auto scene = scene::load_scene(o->scene);
        const auto hertz = read_hertz_errors(o->hertz);
        auto runs = run_pareto(scene, pareto_cases(o->spec), hertz, o->jobs);
        measure_against(runs, read_series_csv(o->reference));
        if (!o->csv.empty()) write_pareto_csv(o->csv, runs);
        std::cout << (o->json ? with_provenance(to_json(runs)).dump() + "\n" : format_pareto(runs));
      }};
}

}  // namespace hvss::bench
