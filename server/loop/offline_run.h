#pragma once
// Runs a simulation against a scripted tool path with no network, as fast as it can, and measures
// what matters: CPU time of this thread per simulated millisecond and per-step time.

#include "server/loop/simulation.h"
#include "server/loop/trajectory.h"

#include <functional>
#include <ostream>

namespace hvss::loop {

struct OfflineSummary {
  long steps = 0;
  double sim_ms = 0;
  double cpu_ms = 0;           // CPU time of the simulation thread
  double realtime_factor = 0;  // sim_ms / cpu_ms: > 1 is faster than real time on one core
  double step_us_median = 0;
  double step_us_p99 = 0;
  double peak_force_n = 0;
  double max_penetration_m = 0;
  int non_finite_steps = 0;
};

// Called after every step with its result and its wall time (µs).
using StepObserver = std::function<void(const StepResult&, double step_us)>;

// Steps `sim` along `path` to its end; `observe` (optional) sees every step.
OfflineSummary run_offline(Simulation& sim, const Trajectory& path,
                           const StepObserver& observe = {});

// An observer that writes one CSV row per step to `out` (writes the header now):
// time_s, tool_x/y/z_m, contact, force_x/y/z_n, penetration_m, step_us, cg_iterations.
StepObserver csv_trace(std::ostream& out);

}  // namespace hvss::loop
