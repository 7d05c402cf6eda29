#include "bench/hvss_bench/stability.h"

#include "common/stats/thread_cpu_time.h"

#include "common/scene/scene_meshes.h"
#include "server/deformation/insert_spring_deformation.h"
#include "server/loop/press_path.h"
#include "server/loop/simulation.h"
#include "server/scene/tissue_scene.h"

#include <spdlog/spdlog.h>

#include <atomic>
#include <cmath>
#include <ctime>
#include <exception>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace hvss::bench {
namespace {

// The failure thresholds of the header comment.
constexpr double kBlowUpSpeed = 2.0;       // m/s
constexpr double kForceBound = 20.0;       // N
constexpr double kPenetrationShare = 0.5;  // of the tool radius
constexpr double kJumpShare = 0.25;        // of the run's peak force so far
constexpr double kJumpFloor = 0.1;         // N
constexpr int kJumpsToFail = 5;
constexpr double kSettledEnergy = 1e-6;  // J
constexpr double kSettleTime = 1.0;      // s at the path's end position, whatever the speed

const char* integrator_name(v1::Integrator i) {
  return i == v1::VERLET ? "verlet" : "implicit_euler";
}

// The scene as the case wants it.
v1::Scene configure(v1::Scene scene, const StabilityCase& c) {
  auto& m = *scene.mutable_methods();
  m.set_deformation(c.deformation);
  m.set_force(c.force);
  scene.set_integrator(c.integrator);
  scene.mutable_timing()->set_tissue_dt_s(c.dt_s);
  switch (c.deformation) {
    case v1::DEFORMATION_PENALTY:
      m.set_penalty_stiffness_n_per_m(m.penalty_stiffness_n_per_m() * c.stiffness_scale);
      break;
    case v1::DEFORMATION_INSERT_SPRING:
      m.set_insert_spring_stiffness_n_per_m(deformation::insert_spring_settings(m).stiffness *
                                            c.stiffness_scale);
      break;
    default:  // contact surface: no contact stiffness; the tissue's modulus instead
      for (auto& o : *scene.mutable_objects()) {
        auto* mat = o.mutable_material();
        mat->set_youngs_modulus_pa(mat->youngs_modulus_pa() * c.stiffness_scale);
      }
      break;
  }
  return scene;
}

}  // namespace

StabilityCase method_case(const std::string& method) {
  StabilityCase c;
  c.method = method;
  if (method == "penalty") {
    c.deformation = v1::DEFORMATION_PENALTY;
    c.force = v1::FORCE_PENALTY;
  } else if (method == "contact_surface") {
    c.deformation = v1::DEFORMATION_CONTACT_SURFACE;
    c.force = v1::FORCE_DEFORMABLE_MODEL;
  } else if (method == "insert_spring") {
    c.deformation = v1::DEFORMATION_INSERT_SPRING;
    c.force = v1::FORCE_INSERT_SPRING;
  } else if (method == "paper") {
    c.deformation = v1::DEFORMATION_CONTACT_SURFACE;
    c.force = v1::FORCE_INSERT_SPRING;
  } else {
    throw std::invalid_argument("stability: unknown method '" + method +
                                "' (penalty, contact_surface, insert_spring, paper)");
  }
  return c;
}

std::vector<StabilityCase> stability_cases(const StabilitySpec& spec) {
  std::vector<StabilityCase> out;
  for (const auto& method : spec.methods) {
    for (const auto& [integrator, dt] : spec.steps) {
      for (double k : spec.stiffness_scales) {
        for (double v : spec.speeds) {
          StabilityCase c = method_case(method);
          c.integrator = integrator;
          c.dt_s = dt;
          c.stiffness_scale = k;
          c.speed = v;
          out.push_back(c);
        }
      }
    }
  }
  return out;
}

StabilityRun run_stability(const v1::Scene& base, const StabilityCase& c, bool guard,
                           double end_s) {
  const v1::Scene scene = configure(base, c);
  auto tissue = scene::build_tissue_scene(scene, scene::load_scene_meshes(scene));
  const auto path = loop::press_tumour_path(tissue);
  const double radius = tissue.tool.radius;
  loop::Simulation sim(scene, std::move(tissue));
  loop::StabilityLimits limits;
  limits.enabled = guard;
  sim.set_stability_limits(limits);

  StabilityRun run;
  run.c = c;
  run.explicit_step_limit_s = sim.tissue().model.explicit_step_limit_estimate();
  const double duration = path.duration() / c.speed + kSettleTime;
  const double end = end_s > 0 ? std::min(end_s, duration) : duration;
  auto fail = [&](const char* reason, double t) {
    if (!run.stable) return;
    run.stable = false;
    run.reason = reason;
    run.fail_time_s = t;
  };
  double previous_force = 0;
  int jumps = 0;
  const double cpu0 = 1e3 * stats::thread_cpu_seconds();
  while (sim.time() < end - 1e-9) {
    const double t = sim.time() + sim.period();
    const loop::StepResult r = sim.step(path.position(t * c.speed));
    ++run.steps;
    if (r.health != loop::StepHealth::kOk) ++run.guarded_steps;
    const auto& model = sim.tissue().model;
    double vmax = 0;
    for (const auto& v : model.velocities()) vmax = std::max(vmax, v.norm());
    const double f = r.force.norm();
    if (!r.finite || !std::isfinite(vmax)) {
      fail("non_finite", t);
      break;  // nothing after a NaN means anything
    }
    run.max_node_speed = std::max(run.max_node_speed, vmax);
    run.peak_force_n = std::max(run.peak_force_n, f);
    run.max_penetration_m = std::max(run.max_penetration_m, r.penetration);
    if (vmax > kBlowUpSpeed) fail("blow_up", t);
    if (f > kForceBound) fail("force_bound", t);
    if (r.penetration > kPenetrationShare * radius) fail("penetration", t);
    if (std::abs(f - previous_force) > std::max(kJumpFloor, kJumpShare * run.peak_force_n)) {
      if (++jumps >= kJumpsToFail) fail("oscillation", t);
    }
    previous_force = f;
    if (!run.stable && !guard) break;  // the map needs the first reason only
  }
  run.cpu_ms = 1e3 * stats::thread_cpu_seconds() - cpu0;
  if (run.stable || guard) run.final_kinetic_j = sim.tissue().model.kinetic_energy();
  if (run.stable && end >= duration && run.final_kinetic_j > kSettledEnergy) {
    fail("not_settled", end);
  }
  return run;
}

std::vector<StabilityRun> run_stability_sweep(const v1::Scene& scene,
                                              const std::vector<StabilityCase>& cases, int jobs) {
  std::vector<StabilityRun> runs(cases.size());
  std::vector<std::exception_ptr> errors(cases.size());
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < cases.size();) {
      try {
        runs[i] = run_stability(scene, cases[i]);
        const auto& r = runs[i];
        spdlog::info("stability {}/{}: {} {} dt {:g} ms k x{:g} speed x{:g}: {}{} ({:.1f} s cpu)",
                     i + 1, cases.size(), r.c.method, integrator_name(r.c.integrator),
                     r.c.dt_s * 1e3, r.c.stiffness_scale, r.c.speed,
                     r.stable ? "stable" : "FAILED ", r.reason, r.cpu_ms * 1e-3);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int j = 1; j < jobs; ++j) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  for (const auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  return runs;
}

nlohmann::json to_json(const std::vector<StabilityRun>& runs) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& r : runs) {
    out.push_back({{"method", r.c.method},
                   {"integrator", integrator_name(r.c.integrator)},
                   {"dt_s", r.c.dt_s},
                   {"stiffness_scale", r.c.stiffness_scale},
                   {"speed", r.c.speed},
                   {"stable", r.stable},
                   {"reason", r.reason},
                   {"fail_time_s", r.fail_time_s},
                   {"peak_force_n", r.peak_force_n},
                   {"max_penetration_m", r.max_penetration_m},
                   {"max_node_speed", r.max_node_speed},
                   {"final_kinetic_j", r.final_kinetic_j},
                   {"steps", r.steps},
                   {"cpu_ms", r.cpu_ms},
                   {"explicit_step_limit_s", r.explicit_step_limit_s}});
  }
  return {{"runs", out}};
}

void write_stability_csv(const std::string& file, const std::vector<StabilityRun>& runs) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error(file + ": cannot write");
  out << "method,integrator,dt_s,stiffness_scale,speed,stable,reason,fail_time_s,peak_force_n,"
         "max_penetration_m,max_node_speed,final_kinetic_j,steps,cpu_ms,explicit_step_limit_s\n";
  for (const auto& r : runs) {
    out << r.c.method << ',' << integrator_name(r.c.integrator) << ',' << r.c.dt_s << ','
        << r.c.stiffness_scale << ',' << r.c.speed << ',' << (r.stable ? 1 : 0) << ',' << r.reason
        << ',' << r.fail_time_s << ',' << r.peak_force_n << ',' << r.max_penetration_m << ','
        << r.max_node_speed << ',' << r.final_kinetic_j << ',' << r.steps << ',' << r.cpu_ms << ','
        << r.explicit_step_limit_s << '\n';
  }
}

std::string format_stability(const std::vector<StabilityRun>& runs) {
  std::ostringstream out;
  out << "method           integrator      dt_ms  k_x   speed  verdict              peak_N  "
         "pen_mm  vmax_m/s\n";
  for (const auto& r : runs) {
    char line[200];
    std::snprintf(line, sizeof line, "%-16s %-15s %5.2f %5.2f %5.1f  %-20s %6.3f %7.3f %9.3g\n",
                  r.c.method.c_str(), integrator_name(r.c.integrator), r.c.dt_s * 1e3,
                  r.c.stiffness_scale, r.c.speed,
                  r.stable ? "stable" : ("FAILED " + r.reason).c_str(), r.peak_force_n,
                  r.max_penetration_m * 1e3, r.max_node_speed);
    out << line;
  }
  return out.str();
}

}  // namespace hvss::bench
