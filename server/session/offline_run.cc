#include "server/session/offline_run.h"

#include "server/session/session.h"

#include "common/stats/percentile.h"
#include "common/stats/thread_cpu_time.h"

#include <spdlog/spdlog.h>

#include <array>
#include <chrono>
#include <cmath>
#include <ctime>
#include <vector>

namespace hvss::session {

trace::TraceSchema offline_trace_schema() {
  return {"server_offline",
          {"time_s", "tool_x_m", "tool_y_m", "tool_z_m", "contact", "force_x_n", "force_y_n",
           "force_z_n", "penetration_m", "step_us", "cg_iterations"},
          "hvss-server"};
}

StepObserver trace_steps(trace::TraceOutput& out) {
  constexpr double kFlushPeriod = 0.1;  // s of simulated time
  return [&out, next_flush = kFlushPeriod](const loop::StepResult& r, double us) mutable {
    const std::array<double, 11> row{r.time,
                                     r.tool.x(),
                                     r.tool.y(),
                                     r.tool.z(),
                                     r.contact ? 1.0 : 0.0,
                                     r.force.x(),
                                     r.force.y(),
                                     r.force.z(),
                                     r.penetration,
                                     us,
                                     static_cast<double>(r.cg_iterations)};
    out.append(row);
    if (r.time >= next_flush) {
      out.flush();
      next_flush += kFlushPeriod;
    }
  };
}

OfflineSummary run_offline(loop::Simulation& sim, const v1::Scene& scene,
                           const loop::Trajectory& path, const StepObserver& observe) {
  OfflineSummary out;
  const long steps = static_cast<long>(std::ceil(path.duration() / sim.period() - 1e-9));
  std::vector<double> step_us, step_cpu_us, contact_cpu_us;
  step_us.reserve(static_cast<std::size_t>(steps));
  Session session(sim, scene);
  SeatCommand command;
  std::vector<const SeatCommand*> newest(static_cast<std::size_t>(sim.tool_count()), nullptr);
  newest[0] = &command;
  step_cpu_us.reserve(static_cast<std::size_t>(steps));
  const double cpu_start = stats::thread_cpu_seconds();
  const tissue::SolverTotals& totals = sim.tissue().model.solver_totals();
  const tissue::SolverTotals start = totals;
  long cg_iterations = 0;
  for (long i = 0; i < steps; ++i) {
    const long hits_before = totals.budget_hits;
    // The tool is where the path is at the end of this step; the command arrives as it is used.
    const double t = static_cast<double>(i + 1) * sim.period();
    command.position = path.position(t);
    command.seq = static_cast<std::uint64_t>(i + 1);
    command.device_time_ns = command.receive_ns = std::llround(t * 1e9);
    const auto t0 = std::chrono::steady_clock::now();
    const double cpu0 = stats::thread_cpu_seconds();
    const loop::StepResult& r = session.step(newest, command.receive_ns)[0].result;
    step_cpu_us.push_back(1e6 * (stats::thread_cpu_seconds() - cpu0));
    if (r.contact) contact_cpu_us.push_back(step_cpu_us.back());
    const double us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    step_us.push_back(us);
    out.peak_force_n = std::max(out.peak_force_n, r.force.norm());
    out.max_penetration_m = std::max(out.max_penetration_m, r.penetration);
    if (!r.finite) ++out.non_finite_steps;
    if (r.health != loop::StepHealth::kOk) ++out.guarded_steps;
    if (r.force_limited) ++out.force_limited_steps;
    if (totals.budget_hits > hits_before) ++out.budget_hit_steps;
    cg_iterations += r.cg_iterations;
    if (observe) observe(r, us);
  }
  out.cpu_ms = 1e3 * (stats::thread_cpu_seconds() - cpu_start);
  out.steps = steps;
  out.sim_ms = 1e3 * sim.time();
  out.realtime_factor = out.cpu_ms > 0 ? out.sim_ms / out.cpu_ms : 0;
  out.step_us_median = stats::percentile(step_us, 0.5);
  out.step_us_p99 = stats::percentile(step_us, 0.99);
  out.step_cpu_us_median = stats::percentile(step_cpu_us, 0.5);
  out.step_cpu_us_p99 = stats::percentile(step_cpu_us, 0.99);
  out.contact_steps = static_cast<long>(contact_cpu_us.size());
  if (!contact_cpu_us.empty()) {
    out.contact_step_cpu_us_median = stats::percentile(contact_cpu_us, 0.5);
    out.contact_step_cpu_us_p99 = stats::percentile(contact_cpu_us, 0.99);
  }
  out.cg_iterations_mean =
      steps > 0 ? static_cast<double>(cg_iterations) / static_cast<double>(steps) : 0;
  if (totals.budget_hits > start.budget_hits) out.worst_residual_left = totals.worst_residual_left;
  if (out.non_finite_steps > 0) {
    spdlog::error("{} steps produced a non-finite tissue state", out.non_finite_steps);
  }
  return out;
}

}  // namespace hvss::session
