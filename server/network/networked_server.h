#pragma once
// The networked server: a DDS adapter around the session core (server/session/
// session.h) at the scene's fixed rate, driven by the seats' ToolCommands over DDS, publishing
// Feedback every step, SessionStatus every second and the deformable objects' meshes (a keyframe
// per object at start and every keyframe_interval_s, so a late joiner or a receiver that lost a
// delta resynchronises; deltas at mesh_rate_hz between).
// When the run ends, a last keyframe brings every object to the final step (in sync or not), and
// SessionStatus SESSION_STOPPING carries that step: a receiver that has reached it holds the
// server's final mesh within the codec's bound (summary.final_meshes, mesh_error_bound_m). The
// server waits (bounded) for its readers to acknowledge both before it exits.
//
// Threads and hand-over (docs/ARCHITECTURE.md):
//  * Cyclone's listener thread decodes ToolCommands into the Reader's latest-value slot; it does
//    nothing else (no writes from listener callbacks);
//  * the simulation thread runs SCHED_FIFO (options.realtime, common/realtime/realtime.h; below
//    the client's servo thread, refused and reported where the process may not), wakes at
//    absolute deadlines (clock_nanosleep TIMER_ABSTIME on CLOCK_MONOTONIC,
//    fixed_rate_schedule.h), takes the newest command of every seat (seat_inbox.h), runs one
//    step of the session core (server/session/session.h: seats and their lease, the Simulation,
//    the local contact model), writes each present seat's Feedback (common/transport/
//    wire_values.h) and, every few steps, MeshDeltas. It is the only thread touching the
//    Simulation. An overrun skips whole missed periods (no catch-up burst) and is counted;
//  * the calling thread waits for SIGINT/SIGTERM with sigtimedwait (no handler, so nothing runs in
//    signal context), logs a status line and writes SessionStatus every second, and ends the run.
// The caller must have blocked `signals` in every thread (pthread_sigmask before any thread, DDS's
// included, is created), or they would kill the process instead of ending the run.

#include "common/netsim/link_impairment.h"
#include "common/realtime/realtime.h"
#include "common/transport/dds_config.h"
#include "hvss/v1/scene.pb.h"
#include "server/loop/simulation.h"

#include <csignal>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace hvss::network {

struct NetworkedServerOptions {
  uint32_t domain = 0;
  std::string session = "hvss";
  double duration_s = 0;              // 0: until a signal
  double mesh_rate_hz = 30.0;         // MeshDelta rate; 0: keyframes only
  double keyframe_interval_s = 1.0;   // periodic keyframes; 0: only at start (and on overflow)
  double mesh_scale_m = 1e-6;         // delta quantization step
  double mesh_threshold_m = 1e-5;     // smallest vertex change a delta sends
  transport::DdsConfigOptions dds;    // e.g. the --security fragment (security_config.h)
  netsim::LinkImpairment impairment;  // latency injection on every topic (docs/LATENCY.md); none
  // The simulation thread's scheduling (hvss-server's --rt-priority defaults to
  // realtime::kSimulationPriority; here 0, off); DDS and the status thread stay normal.
  realtime::Request realtime{.rttime = realtime::kSimulationRttime};
};

// One object's exact positions (doubles, x0 y0 z0 x1 ...) at the step of its last mesh message.
struct FinalMesh {
  uint32_t object_id = 0;
  std::string object;
  uint64_t step = 0;
  std::vector<double> positions;
};

struct SeatSummary {
  uint32_t seat = 0;
  uint64_t commands = 0;  // valid ToolCommands delivered for the seat
  uint64_t joins = 0, leaves = 0, driver_changes = 0;
  uint64_t present_steps = 0;
  uint64_t last_command_seq = 0;
};

struct NetworkedServerSummary {
  uint64_t steps = 0;
  double elapsed_s = 0;
  double rate_hz = 0;  // steps / elapsed wall time
  double step_us_median = 0, step_us_p99 = 0, step_us_max = 0;
  // The same steps in the simulation thread's CPU time: wall minus CPU is time it was not
  // running (preempted, or waiting in the kernel).
  double step_cpu_us_median = 0, step_cpu_us_p99 = 0, step_cpu_us_max = 0;
  uint64_t overruns = 0;
  uint64_t cpu_bound_overruns = 0;  // overruns whose step alone took more CPU time than a period
  // The schedule's own accounting (fixed_rate_schedule.h): periods = steps + skipped_periods, and
  // periods is floor(schedule_elapsed_s / period_s) or one less.
  uint64_t skipped_periods = 0;
  uint64_t periods = 0;
  double period_s = 0;
  double schedule_elapsed_s = 0;   // schedule start -> end of the last step
  uint64_t commands_received = 0;  // valid ToolCommands, all seats
  uint64_t last_command_seq = 0;   // seat 0's newest one a step used
  std::vector<SeatSummary> seats;  // one per tool of the Simulation
  uint64_t feedback_sent = 0;
  uint64_t write_failures = 0;
  uint64_t mesh_keyframes_sent = 0, mesh_deltas_sent = 0;
  uint64_t mesh_keyframe_bytes = 0, mesh_delta_bytes = 0;  // protobuf payloads written
  uint64_t final_mesh_step = 0;   // step of the last mesh message (= SESSION_STOPPING's step)
  double mesh_error_bound_m = 0;  // per component: max(scale / 2, threshold) (mesh_codec.h)
  std::vector<FinalMesh> final_meshes;
  uint64_t contact_steps = 0;
  // n^T S n of the local contact models sent (server/session/feedback_model.h), over the steps
  // with a valid one.
  uint64_t model_steps = 0;
  double model_normal_stiffness_mean = 0, model_normal_stiffness_max = 0;  // N/m
  double peak_force_n = 0;
  uint64_t non_finite_steps = 0;
  // The stability guard (loop/stability_guard.h): steps it subdivided or undid, and seat-steps
  // whose force it scaled down to StabilityLimits::max_tool_force.
  uint64_t guarded_steps = 0, force_limited_steps = 0;
  std::map<std::string, uint64_t> dropped;  // "ToolCommand" -> count, "ToolCommand.<reason>" ...
  bool stopped_by_signal = false;
  realtime::Report realtime;  // what the simulation thread got (and whether it was demoted)
};

// Runs until options.duration_s has passed or one of `signals` arrives; seats 0 ..
// sim.tool_count() - 1. Throws on DDS set-up failure.
NetworkedServerSummary run_networked(loop::Simulation& sim, const v1::Scene& scene,
                                     const NetworkedServerOptions& options,
                                     const sigset_t& signals);

}  // namespace hvss::network
