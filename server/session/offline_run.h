#pragma once
// Runs a simulation against a scripted tool path with no network, as fast as it can, through the
// session core (session.h: the scripted path is seat 0's commands, so the step is the one the
// networked server runs, local contact model included), and measures what matters: CPU time of
// this thread per simulated millisecond and per-step time.

#include "common/trace/trace_output.h"
#include "hvss/v1/scene.pb.h"
#include "server/loop/simulation.h"
#include "server/loop/trajectory.h"

#include <functional>

namespace hvss::session {

struct OfflineSummary {
  long steps = 0;
  double sim_ms = 0;
  double cpu_ms = 0;           // CPU time of the simulation thread
  double realtime_factor = 0;  // sim_ms / cpu_ms: > 1 is faster than real time on one core
  double step_us_median = 0;  // wall time
  double step_us_p99 = 0;
  // Thread CPU time per step: what a step costs on a shared machine, where the wall time also
  // counts the time other processes held the core.
  double step_cpu_us_median = 0;
  double step_cpu_us_p99 = 0;
  long contact_steps = 0;  // steps with a tool in contact, and their CPU time per step
  double contact_step_cpu_us_median = 0;
  double contact_step_cpu_us_p99 = 0;
  double peak_force_n = 0;
  double max_penetration_m = 0;
  int non_finite_steps = 0;
  int guarded_steps = 0;        // subdivided or undone by the stability guard
  int force_limited_steps = 0;  // force scaled down to the guard's bound
  // The tissue's step deadline (server/tissue/solver_options.h, step_budget; none unless the
  // scene sets solver.step_budget_fraction): server steps with a tissue sub-step that hit it, and
  // the largest relative CG residual such a sub-step left (carried into the next one).
  long budget_hit_steps = 0;
  double worst_residual_left = 0;
  double cg_iterations_mean = 0;  // per server step, over all steps
};

// Called after every step with its result and its wall time (µs).
using StepObserver = std::function<void(const loop::StepResult&, double step_us)>;

// Steps `sim` (of `scene`, one tool) along `path` to its end; `observe` (optional) sees every
// step.
OfflineSummary run_offline(loop::Simulation& sim, const v1::Scene& scene,
                           const loop::Trajectory& path, const StepObserver& observe = {});

// The offline trace's columns: time_s, tool_x/y/z_m, contact, force_x/y/z_n, penetration_m,
// step_us, cg_iterations.
trace::TraceSchema offline_trace_schema();
// An observer that appends one row per step to `out` (opened with offline_trace_schema(); CSV or
// durable records by its file name, common/trace/trace_output.h) and flushes it every 100 ms of
// simulated time, so a killed run keeps its trace up to the last flush.
StepObserver trace_steps(trace::TraceOutput& out);

}  // namespace hvss::session
