#pragma once
// The networked server (issue #4): the simulation at the scene's fixed rate, driven by the seats'
// ToolCommands over DDS, publishing Feedback every step, SessionStatus every second and the
// deformable objects' meshes (a keyframe per object at start, deltas at mesh_rate_hz).
//
// Threads and hand-over (DESIGN.md, Data flow):
//  * Cyclone's listener thread decodes ToolCommands into the Reader's latest-value slot; it does
//    nothing else (no writes from listener callbacks);
//  * the simulation thread wakes at absolute deadlines (clock_nanosleep TIMER_ABSTIME on
//    CLOCK_MONOTONIC), takes the newest pose of seat 0 (the tool start before any command), steps,
//    writes Feedback and, every few steps, MeshDeltas. It is the only thread touching the
//    Simulation. An overrun skips whole missed periods (no catch-up burst) and is counted;
//  * the calling thread waits for SIGINT/SIGTERM with sigtimedwait (no handler, so nothing runs in
//    signal context), logs a status line and writes SessionStatus every second, and ends the run.
// The caller must have blocked `signals` in every thread (pthread_sigmask before any thread, DDS's
// included, is created), or they would kill the process instead of ending the run.

#include "hvss/v1/scene.pb.h"
#include "server/loop/simulation.h"

#include <csignal>
#include <cstdint>
#include <map>
#include <string>

namespace hvss::network {

struct NetworkedServerOptions {
  uint32_t domain = 0;
  std::string session = "hvss";
  double duration_s = 0;           // 0: until a signal
  double mesh_rate_hz = 30.0;      // MeshDelta rate; 0: keyframes only
  double mesh_scale_m = 1e-6;      // delta quantization step
  double mesh_threshold_m = 1e-5;  // smallest vertex change a delta sends
};

struct NetworkedServerSummary {
  uint64_t steps = 0;
  double elapsed_s = 0;
  double rate_hz = 0;  // steps / elapsed wall time
  double step_us_median = 0, step_us_p99 = 0, step_us_max = 0;
  uint64_t overruns = 0;
  uint64_t commands_received = 0;  // valid ToolCommands of seat 0
  uint64_t last_command_seq = 0;   // newest one a step used
  uint64_t feedback_sent = 0;
  uint64_t write_failures = 0;
  uint64_t mesh_keyframes_sent = 0, mesh_deltas_sent = 0;
  uint64_t contact_steps = 0;
  double peak_force_n = 0;
  uint64_t non_finite_steps = 0;
  std::map<std::string, uint64_t> dropped;  // "ToolCommand" -> count, "ToolCommand.<reason>" ...
  bool stopped_by_signal = false;
};

// Runs until options.duration_s has passed or one of `signals` arrives. Throws on DDS set-up
// failure.
NetworkedServerSummary run_networked(loop::Simulation& sim, const v1::Scene& scene,
                                     const NetworkedServerOptions& options,
                                     const sigset_t& signals);

}  // namespace hvss::network
