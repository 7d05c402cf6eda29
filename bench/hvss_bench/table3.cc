#include "bench/hvss_bench/table3.h"

#include "bench/hvss_bench/haptic_replay.h"
#include "bench/hvss_bench/scene_run.h"
#include "common/haptics/force_variance.h"
#include "common/scene/method_names.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <map>
#include <sstream>

namespace hvss::bench {
namespace {

using Vec = Eigen::Vector3d;

nlohmann::json to_json(const Vec& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

HapticSignals replay(const SceneRun& run, const Table3Options& o) {
  std::vector<double> times;
  std::vector<Vec> forces;
  for (const auto& r : run.steps) {
    times.push_back(r.time);
    forces.push_back(r.force);
  }
  return replay_at_haptic_rate(times, forces, run.period,
                               static_cast<double>(run.steps.size()) * run.period,
                               {o.haptic_rate_hz, o.force_threshold, o.smooth_steps});
}

nlohmann::json penetration(const SceneRun& run) {
  double max = 0, sum_sq = 0;
  int contact_steps = 0;
  for (const auto& r : run.steps) {
    max = std::max(max, r.penetration);
    if (r.contact) {
      sum_sq += r.penetration * r.penetration;
      ++contact_steps;
    }
  }
  return {{"max", max},
          {"rms", contact_steps ? std::sqrt(sum_sq / contact_steps) : 0.0},
          {"contact_steps", contact_steps}};
}

}  // namespace

nlohmann::json table3(const v1::Scene& scene, const Table3Options& o) {
  nlohmann::json out;
  out["raw"] = nlohmann::json::object();
  out["mapped"] = nlohmann::json::object();
  out["peak_force_n"] = nlohmann::json::object();
  for (const auto& [name, force] : scene::force_methods()) {
    // A penalty force measures penetration, which the contact-surface deformation removes by
    // construction (it would read 0 N): the penalty row runs with its own penalty deformation.
    const auto deformation = force == v1::FORCE_PENALTY ? v1::DEFORMATION_PENALTY : o.deformation;
    spdlog::info("table3: deformation {} with force {}", v1::DeformationMethod_Name(deformation),
                 name);
    const auto run = run_press_tumour(scene, deformation, force);
    const auto s = replay(run, o);
    out["raw"][name] = to_json(haptics::force_variance(s.raw));
    out["mapped"][name] = to_json(haptics::force_variance(s.mapped));
    double peak = 0;
    for (const auto& f : s.raw) peak = std::max(peak, f.norm());
    out["peak_force_n"][name] = peak;
    // The paper's system: its deformation with insert-spring force, mapped and smoothed.
    if (force == v1::FORCE_INSERT_SPRING) {
      out["smoothed"] = to_json(haptics::force_variance(s.smoothed));
      for (const auto& [dname, d] : scene::deformation_methods()) {
        if (d == deformation) out["penetration"][dname] = penetration(run);
      }
    }
  }
  // Penetration of the other deformation methods, each with the paper's insert-spring force.
  for (const auto& [dname, d] : scene::deformation_methods()) {
    if (d == o.deformation) continue;
    spdlog::info("table3: penetration of deformation {}", dname);
    out["penetration"][dname] = penetration(run_press_tumour(scene, d, v1::FORCE_INSERT_SPRING));
  }
  out["settings"] = {{"deformation", v1::DeformationMethod_Name(o.deformation)},
                     {"haptic_rate_hz", o.haptic_rate_hz},
                     {"force_threshold_n", o.force_threshold},
                     {"smooth_steps", o.smooth_steps},
                     {"units", "N^2 (variance), m (penetration)"}};
  return out;
}

std::string format_table3(const nlohmann::json& t) {
  std::ostringstream out;
  auto row = [&](const std::string& label, const nlohmann::json& v) {
    char line[160];
    std::snprintf(line, sizeof line, "%-26s %12.4g %12.4g %12.4g\n", label.c_str(),
                  v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
    out << line;
  };
  out << "Eq. 2 variance of the device-rate force, per axis (N^2)\n";
  char head[160];
  std::snprintf(head, sizeof head, "%-26s %12s %12s %12s\n", "", "x", "y", "z");
  out << head;
  for (const char* m : {"penalty", "deformable_model", "insert_spring"}) row(m, t["raw"][m]);
  for (const char* m : {"penalty", "deformable_model", "insert_spring"}) {
    row(std::string(m) + " + map", t["mapped"][m]);
  }
  row("insert_spring + map+smooth", t["smoothed"]);
  out << "\nPenetration left by each deformation method (mm)\n";
  for (const char* d : {"penalty", "contact_surface", "insert_spring"}) {
    const auto& p = t["penetration"][d];
    char line[160];
    std::snprintf(line, sizeof line, "%-26s max %8.3f   rms %8.3f\n", d,
                  1e3 * p["max"].get<double>(), 1e3 * p["rms"].get<double>());
    out << line;
  }
  return out.str();
}

}  // namespace hvss::bench
