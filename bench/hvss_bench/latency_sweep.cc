#include "bench/hvss_bench/latency_sweep.h"

#include "common/trace/csv_rows.h"

#include "client/servo/trace_writer.h"
#include "common/scene/scene_meshes.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace hvss::bench {
namespace {

bool is_reference(const LatencyCase& c) { return c.delay_s == 0 && c.jitter_s == 0 && c.loss == 0; }

}  // namespace

std::vector<LatencyCase> sweep_cases(const SweepSpec& spec) {
  std::vector<LatencyCase> cases;
  for (const Strategy s : spec.strategies) {
    cases.push_back({s, 0, 0, 0});
    for (const double d : spec.delays_ms) {
      for (const double j : spec.jitter_fractions) {
        if (d == 0 && j != 0) continue;
        for (const double l : spec.losses) {
          const LatencyCase c{s, d * 1e-3, j * d * 1e-3, l};
          if (!is_reference(c)) cases.push_back(c);
        }
      }
    }
  }
  return cases;
}

std::vector<LatencyRun> run_sweep(const v1::Scene& scene, const std::vector<LatencyCase>& cases,
                                  const LatencyOptions& options, int jobs) {
  // Add the missing references at the end; they are dropped from the result.
  std::vector<LatencyCase> all = cases;
  std::vector<Strategy> strategies;
  for (const auto& c : cases) {
    if (std::find(strategies.begin(), strategies.end(), c.strategy) == strategies.end())
      strategies.push_back(c.strategy);
  }
  for (const Strategy s : strategies) {
    const bool have = std::any_of(cases.begin(), cases.end(), [s](const LatencyCase& c) {
      return c.strategy == s && is_reference(c);
    });
    if (!have) all.push_back({s, 0, 0, 0});
  }

  const auto meshes = scene::load_scene_meshes(scene);
  std::vector<LatencyRun> runs(all.size());
  std::atomic<std::size_t> next{0};
  std::vector<std::exception_ptr> errors(all.size());
  auto worker = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < all.size();) {
      try {
        runs[i] = run_latency_case(scene, meshes, all[i], options);
        const auto& r = runs[i];
        spdlog::info(
            "latency {}/{}: {} delay {:g} ms jitter {:g} ms loss {:g}: {} ({}), peak {:.3f} N, "
            "E {:.2e} J (min {:.2e}), swings {}, episodes {}, round trip {:.1f} ms, {:.1f} s",
            i + 1, all.size(), to_string(r.c.strategy), r.c.delay_s * 1e3, r.c.jitter_s * 1e3,
            r.c.loss, r.stable ? "stable" : "UNSTABLE", r.reason, r.peak_force_n, r.energy_j,
            r.min_energy_j, r.force_swings, r.contact_episodes, r.mean_round_trip_ms, r.seconds);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  std::vector<std::thread> threads;
  for (int t = 1; t < std::max(1, jobs); ++t) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  for (const auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }

  std::map<Strategy, const LatencyRun*> reference;
  for (const auto& r : runs) {
    if (is_reference(r.c)) reference[r.c.strategy] = &r;
  }
  for (auto& r : runs) {
    const auto& ref = reference.at(r.c.strategy)->device_force;
    r.rms_error_rel = rms_error_rel(r.device_force, ref);
    r.rms_error_contact_rel = rms_error_contact_rel(r.device_force, ref);
  }
  runs.resize(cases.size());
  return runs;
}

nlohmann::ordered_json to_json(const std::vector<LatencyRun>& runs) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const auto& r : runs) {
    nlohmann::ordered_json j;  // keys in the order the issue lists them
    j["strategy"] = to_string(r.c.strategy);
    j["delay_ms"] = r.c.delay_s * 1e3;
    j["jitter_ms"] = r.c.jitter_s * 1e3;
    j["loss"] = r.c.loss;
    j["stable"] = r.stable;
    j["reason"] = r.reason;
    j["rms_error_rel"] = r.rms_error_rel;
    j["rms_error_contact_rel"] = r.rms_error_contact_rel;
    j["variance"] = {r.variance.x(), r.variance.y(), r.variance.z()};
    j["energy_j"] = r.energy_j;
    j["min_energy_j"] = r.min_energy_j;
    j["peak_force_n"] = r.peak_force_n;
    list.push_back(std::move(j));
  }
  return {{"runs", list}};
}

void write_csv(const std::filesystem::path& file, const std::vector<LatencyRun>& runs) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error(file.string() + ": cannot write");
  out << "strategy,delay_ms,jitter_ms,loss,stable,reason,rms_error_rel,rms_error_contact_rel,"
         "variance_x,variance_y,"
         "variance_z,energy_j,peak_force_n,max_penetration_mm,min_energy_j,force_limit_s,"
         "force_swings,contact_episodes,mean_round_trip_ms,commands_lost,feedback_lost,watchdog_"
         "timeouts,"
         "guard_ticks\n";
  out.precision(9);
  for (const auto& r : runs) {
    out << to_string(r.c.strategy) << ',' << r.c.delay_s * 1e3 << ',' << r.c.jitter_s * 1e3 << ','
        << r.c.loss << ',' << (r.stable ? "true" : "false") << ',' << r.reason << ','
        << r.rms_error_rel << ',' << r.rms_error_contact_rel << ',' << r.variance.x() << ','
        << r.variance.y() << ',' << r.variance.z() << ',' << r.energy_j << ',' << r.peak_force_n
        << ',' << r.max_penetration_m * 1e3 << ',' << r.min_energy_j << ',' << r.force_limit_s
        << ',' << r.force_swings << ',' << r.contact_episodes << ',' << r.mean_round_trip_ms << ','
        << r.commands_lost << ',' << r.feedback_lost << ',' << r.watchdog_timeouts << ','
        << r.guard_ticks << '\n';
  }
}

std::vector<std::filesystem::path> write_traces(const std::string& prefix,
                                                const std::vector<LatencyRun>& runs) {
  std::vector<std::filesystem::path> files;
  for (const auto& r : runs) {
    if (r.trace.empty()) continue;
    char name[128];
    std::snprintf(name, sizeof name, "%s_%gms_%gms_%g", to_string(r.c.strategy), r.c.delay_s * 1e3,
                  r.c.jitter_s * 1e3, r.c.loss);
    const std::filesystem::path client = prefix + name + ".csv";
    const std::filesystem::path server = prefix + name + "_server.csv";
    std::ofstream out(client);
    if (!out) throw std::runtime_error(client.string() + ": cannot write");
    trace::write_csv_header(out, servo::trace_columns());
    for (const auto& row : r.trace) trace::write_csv_row(out, servo::trace_values(row));
    std::ofstream sv(server);
    if (!sv) throw std::runtime_error(server.string() + ": cannot write");
    sv.precision(9);
    sv << "t_s,command_seq,tool_x_m,tool_y_m,tool_z_m,force_x_n,force_y_n,force_z_n,model_valid,"
          "normal_stiffness_n_per_m\n";
    for (const auto& s : r.server_trace) {
      sv << s.time_s << ',' << s.command_seq << ',' << s.tool.x() << ',' << s.tool.y() << ','
         << s.tool.z() << ',' << s.force.x() << ',' << s.force.y() << ',' << s.force.z() << ','
         << (s.model_valid ? 1 : 0) << ',' << s.normal_stiffness_n_per_m << '\n';
    }
    files.push_back(client);
    files.push_back(server);
  }
  return files;
}

std::string format_table(const std::vector<LatencyRun>& runs) {
  std::ostringstream out;
  char line[256];
  std::snprintf(line, sizeof line, "%-18s %7s %7s %5s %-8s %-20s %8s %8s %10s %10s %8s %7s %6s\n",
                "strategy", "delay", "jitter", "loss", "verdict", "reason", "rms_rel", "rms_ctc",
                "var_z", "minE_J", "peak_N", "pen_mm", "swings");
  out << line;
  for (const auto& r : runs) {
    std::snprintf(line, sizeof line,
                  "%-18s %7.1f %7.1f %5.2f %-8s %-20s %8.4f %8.4f %10.3g %10.3g %8.3f %7.3f %6d\n",
                  to_string(r.c.strategy), r.c.delay_s * 1e3, r.c.jitter_s * 1e3, r.c.loss,
                  r.stable ? "stable" : "UNSTABLE", r.reason.c_str(), r.rms_error_rel,
                  r.rms_error_contact_rel, r.variance.z(), r.min_energy_j, r.peak_force_n,
                  r.max_penetration_m * 1e3, r.force_swings);
    out << line;
  }
  return out.str();
}

}  // namespace hvss::bench
