#include "bench/hvss_bench/hertz.h"

#include "common/stats/thread_cpu_time.h"

#include "common/scene/method_names.h"
#include "common/scene/scene_meshes.h"
#include "server/loop/simulation.h"
#include "server/scene/tissue_scene.h"

#include <spdlog/spdlog.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <sstream>
#include <stdexcept>

namespace hvss::bench {
namespace {

// Holds the tool at `centre` until the block is at rest; returns the force then and the steps.
std::pair<double, int> settle(loop::Simulation& sim, const Eigen::Vector3d& centre,
                              const HertzOptions& o, bool& settled) {
  std::deque<double> window;
  for (int k = 1; k <= o.max_steps_per_depth; ++k) {
    const loop::StepResult r = sim.step(centre);
    if (!r.finite) throw std::runtime_error("hertz: the tissue state became non-finite");
    const double f = r.force.z();
    spdlog::trace("hertz step {}: F = {:.9g} N, cg {}", k, f, r.cg_iterations);
    window.push_back(f);
    if (static_cast<int>(window.size()) > o.rest_window) window.pop_front();
    if (static_cast<int>(window.size()) == o.rest_window) {
      const auto [lo, hi] = std::minmax_element(window.begin(), window.end());
      if (*hi - *lo <= o.rest_tolerance * std::abs(f)) return {f, k};
    }
  }
  settled = false;
  return {window.empty() ? 0.0 : window.back(), o.max_steps_per_depth};
}

HertzRun run_model(v1::Scene scene, v1::TissueModel model, const HertzOptions& o) {
  scene.mutable_objects(0)->set_model(model);
  const scene::SceneMeshes meshes = scene::load_scene_meshes(scene);
  scene::TissueScene tissue = scene::build_tissue_scene(scene, meshes);
  HertzRun run;
  run.model = scene::tissue_model_name(model);
  run.nodes = tissue.model.node_count();
  run.tetrahedra = static_cast<int>(meshes.objects[0].mesh.tets.size());
  const double radius = tissue.tool.radius;
  const Eigen::Vector3d start = tissue.tool.start;
  // The undeformed top surface: the highest node (the block's top is flat).
  double top = -1e300;
  for (const auto& p : tissue.model.rest_positions()) top = std::max(top, p.z());
  loop::Simulation sim(scene, std::move(tissue));
  const double cpu0 = stats::thread_cpu_seconds();
  for (int k = 0; k < o.depths; ++k) {
    const double ratio =
        o.depths == 1 ? o.min_depth_ratio
                      : o.min_depth_ratio * std::pow(o.max_depth_ratio / o.min_depth_ratio,
                                                     static_cast<double>(k) / (o.depths - 1));
    const double depth = ratio * radius;
    const Eigen::Vector3d centre(start.x(), start.y(), top + radius - depth);
    const auto [force, steps] = settle(sim, centre, o, run.settled);
    run.samples.emplace_back(depth, force);
    run.steps.push_back(steps);
    spdlog::info("hertz {}: d = {:.4g} mm, F = {:.5g} mN (Hertz {:.5g} mN), {} steps", run.model,
                 depth * 1e3, force * 1e3,
                 hertz_force(scene.objects(0).material().youngs_modulus_pa(),
                             scene.objects(0).material().poisson_ratio(), radius, depth) *
                     1e3,
                 steps);
  }
  run.cpu_s = stats::thread_cpu_seconds() - cpu0;
  const auto& m = scene.objects(0).material();
  run.rel_error = max_relative_error(run.samples, m.youngs_modulus_pa(), m.poisson_ratio(), radius);
  run.exponent = fitted_exponent(run.samples);
  return run;
}

}  // namespace

double hertz_force(double e, double nu, double r, double d) {
  return 4.0 / 3.0 * e / (1 - nu * nu) * std::sqrt(r) * std::pow(d, 1.5);
}

double max_relative_error(const std::vector<std::pair<double, double>>& samples, double e,
                          double nu, double r) {
  double worst = 0;
  for (const auto& [d, f] : samples) {
    worst = std::max(worst, std::abs(f / hertz_force(e, nu, r, d) - 1));
  }
  return worst;
}

double fitted_exponent(const std::vector<std::pair<double, double>>& samples) {
  // Least squares of y = log F against x = log d; non-positive forces have no logarithm and make
  // the fit meaningless (NaN, reported as such).
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(samples.size());
  for (const auto& [d, f] : samples) {
    if (!(d > 0) || !(f > 0)) return std::nan("");
    const double x = std::log(d), y = std::log(f);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

HertzResult run_hertz(const v1::Scene& scene, const std::vector<v1::TissueModel>& models,
                      const HertzOptions& options) {
  if (scene.objects_size() != 1) {
    throw std::invalid_argument("hertz: the scene must have exactly one deformable object");
  }
  if (options.depths < 2 || !(options.min_depth_ratio > 0) ||
      !(options.max_depth_ratio > options.min_depth_ratio)) {
    throw std::invalid_argument("hertz: need >= 2 depths and 0 < min ratio < max ratio");
  }
  HertzResult out;
  out.e = scene.objects(0).material().youngs_modulus_pa();
  out.nu = scene.objects(0).material().poisson_ratio();
  out.r = scene.tool().radius();
  for (v1::TissueModel m : models) out.runs.push_back(run_model(scene, m, options));
  return out;
}

nlohmann::json to_json(const HertzResult& result) {
  nlohmann::json models = nlohmann::json::object();
  for (const HertzRun& r : result.runs) {
    nlohmann::json samples = nlohmann::json::array();
    for (const auto& [d, f] : r.samples) samples.push_back({d, f});
    models[r.model] = {{"samples", samples},         {"rel_error", r.rel_error},
                       {"exponent", r.exponent},     {"settled", r.settled},
                       {"steps", r.steps},           {"nodes", r.nodes},
                       {"tetrahedra", r.tetrahedra}, {"cpu_s", r.cpu_s}};
  }
  return {{"E", result.e}, {"nu", result.nu}, {"R", result.r}, {"models", models}};
}

std::string format_table(const HertzResult& result) {
  std::ostringstream out;
  out.precision(4);
  out << "Hertz: E = " << result.e << " Pa, nu = " << result.nu << ", R = " << result.r * 1e3
      << " mm; F in mN\n";
  out << "   d (mm)     Hertz";
  for (const HertzRun& r : result.runs) out << "  " << r.model << " (rel. error)";
  out << "\n";
  if (result.runs.empty()) return out.str();
  for (std::size_t k = 0; k < result.runs[0].samples.size(); ++k) {
    const double d = result.runs[0].samples[k].first;
    const double h = hertz_force(result.e, result.nu, result.r, d);
    out << std::fixed;
    out.precision(4);
    out << "  " << d * 1e3 << "  " << h * 1e3;
    for (const HertzRun& r : result.runs) {
      const double f = r.samples[k].second;
      out << "  " << f * 1e3 << " (" << std::showpos << 100 * (f / h - 1) << std::noshowpos
          << " %)";
    }
    out << "\n";
  }
  for (const HertzRun& r : result.runs) {
    out << r.model << ": max rel. error " << 100 * r.rel_error << " %, exponent " << r.exponent
        << (r.settled ? "" : " (NOT all depths settled)") << ", " << r.nodes << " nodes / "
        << r.tetrahedra << " tets, " << r.cpu_s << " s CPU\n";
  }
  return out.str();
}

}  // namespace hvss::bench
