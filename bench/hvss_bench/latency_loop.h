#pragma once
// One closed-loop run of the latency experiment (docs/LATENCY.md), in-process on a virtual clock,
// no DDS:
//
//   simulated PHANToM + hand on the press_tumour path
//     -> servo tick at 1 kHz (client/servo/servo_loop.h, the client's own code)
//     -> ToolCommand through a delay line (client -> server, common/netsim)
//     -> the session core hvss-server runs (server/session/session.h: the seat and its lease,
//        loop::Simulation::step at the scene's server rate on the real kidney scene, the stiffness
//        estimate and the local contact model), commands and feedback through the same wire
//        conversions as the processes (common/transport/wire_values.h)
//     -> a delay line (server -> client) -> the servo's feedback buffer -> next tick.
//
// Order of events at one virtual time t (ns): feedback due by t is handed to the servo; the servo
// ticks (device read, command published at t, force written, the device advances one period);
// then every server step due by t runs on the latest command delivered by t, and its feedback
// leaves at t. So with zero delay the loop still has one servo period of transport lag (the
// command of tick t is answered at tick t + 1 ms), as a real loopback run has ~1-2 ms.
//
// Everything is deterministic for a case and a seed: the delay lines draw from seeded generators,
// the simulation has a fixed period and the device steps exactly one period per write.

#include "client/servo/servo_loop.h"
#include "common/scene/scene_meshes.h"
#include "hvss/v1/scene.pb.h"

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace hvss::bench {

enum class Strategy {
  naive,              // hold the last response force; no local model, no watchdog, no guard
  local_model,        // the server's local contact model evaluated at the current device position
  local_model_guard,  // local model + passivity observer/controller + feedback watchdog
};

const char* to_string(Strategy s);
// Throws std::invalid_argument for an unknown name.
Strategy strategy_from_string(const std::string& name);

struct LatencyCase {
  Strategy strategy = Strategy::local_model_guard;
  double delay_s = 0;   // one-way, each direction
  double jitter_s = 0;  // standard deviation of a uniform jitter on each message (FIFO kept)
  double loss = 0;      // stationary loss rate of a Gilbert-Elliott (bursty) channel, each way
};

struct LatencyOptions {
  double start_s = 0;     // where on the press_tumour path the run starts (s)
  double duration_s = 0;  // how long it runs (s); 0: to the end of the path
  bool map = true;        // the client's map step (Eq. 1 corrected), as hvss-client runs it
  std::uint64_t seed = 1;
  double loss_burst_messages = 4;      // mean length of a Gilbert-Elliott loss burst (messages)
  int model_fade_ticks = 0;            // the local model's cross-fade; 0: the client's default
  double common_force_follow_s = -1;   // the map's commonForce follower; < 0: the client's default
  double common_force_hysteresis = 0;  // the estimator's mode hysteresis; < 1: the client's default
  bool limit_rendered_stiffness = true;      // client/render/stiffness_limit.h (as the client does)
  std::string stiffness_source = "bounded";  // server/session/feedback_model.h StiffnessSource
  bool keep_trace = false;  // keep the per-tick servo rows and per-step server rows
};

// One server step as the run saw it (LatencyRun::server_trace).
struct ServerStepRow {
  double time_s = 0;                                // virtual time the step ran at
  std::uint64_t command_seq = 0;                    // the command it used (0: none yet)
  Eigen::Vector3d tool = Eigen::Vector3d::Zero();   // m
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  // response force, N
  bool model_valid = false;
  double normal_stiffness_n_per_m = 0;  // n^T S n of the local model sent
};

struct LatencyRun {
  LatencyCase c;
  bool stable = true;
  std::string reason;        // "ok", or the failed criteria joined by '+'
  double rms_error_rel = 0;  // filled by the sweep (needs the 0-ms run of the same strategy)
  // The same over the ticks in contact (rms_error_contact), relative to the reference's RMS force
  // over those ticks: how wrong the felt force is while there is one.
  double rms_error_contact_rel = 0;
  Eigen::Vector3d variance = Eigen::Vector3d::Zero();  // Eq. 2 of the device force, N^2
  double energy_j = 0;           // passivity-observer energy at the device port at the end, J
  double min_energy_j = 0;       // its minimum over the run, J (what the verdict reads)
  double peak_force_n = 0;       // device force
  double max_penetration_m = 0;  // deepest tool penetration over the server steps
  // Diagnostics behind the verdict.
  double force_limit_s = 0;  // longest stretch with the force at the ceiling, s
  int force_swings = 0;      // |F| reversals larger than the hysteresis (oscillation count)
  int contact_episodes = 0;  // times |F| rose to touch_fraction x peak from below release_fraction
  double mean_round_trip_ms = 0;  // from the seq echo: tick time - command time of the model
  std::uint64_t commands_lost = 0, feedback_lost = 0, watchdog_timeouts = 0, guard_ticks = 0;
  double seconds = 0;                         // wall time of the run (informative only)
  std::vector<Eigen::Vector3d> device_force;  // per servo tick, N (for the RMS error)
  std::vector<servo::TraceRow> trace;         // per servo tick (LatencyOptions::keep_trace)
  std::vector<ServerStepRow> server_trace;    // per server step (LatencyOptions::keep_trace)
};

// Verdict thresholds (latency_loop.cc explains each).
struct VerdictRules {
  double limit_fraction = 0.95;      // |F| >= this x the force ceiling counts as "at the limit"
  double limit_time_s = 0.1;         // ... for this long in one stretch
  double energy_tolerance_j = 1e-4;  // running port energy below -this: energy generated
  double swing_fraction = 0.25;      // swing hysteresis, fraction of the run's peak force
  double swing_floor_n = 0.05;       // ... but at least this
  int max_swings = 12;               // more |F| reversals than this: oscillation
  double touch_fraction = 0.2;       // a contact episode starts when |F| exceeds this x peak ...
  double release_fraction = 0.02;    // ... after having fallen below this x peak (a release)
  int max_episodes = 2;              // press_tumour touches once: more episodes = bouncing
};

// Runs one case. `meshes` are the scene's (loaded once by the caller, shared read-only).
LatencyRun run_latency_case(const v1::Scene& scene, const scene::SceneMeshes& meshes,
                            const LatencyCase& c, const LatencyOptions& options,
                            const VerdictRules& rules = {});

// RMS over ticks of |F - F_ref| (common length) divided by the reference's peak force.
double rms_error_rel(const std::vector<Eigen::Vector3d>& run,
                     const std::vector<Eigen::Vector3d>& reference);
// Over the ticks where the reference is in contact (|F_ref| >= contact_fraction x its peak):
// RMS of |F - F_ref| divided by the RMS of |F_ref| over the same ticks. 0 with no such tick.
double rms_error_contact_rel(const std::vector<Eigen::Vector3d>& run,
                             const std::vector<Eigen::Vector3d>& reference,
                             double contact_fraction = 0.02);

}  // namespace hvss::bench
