#pragma once
// The server's session core, with no transport: one call per server period takes each seat's
// newest command as a plain value and gives each present seat its Feedback as a plain value
// (common/session/values.h):
//
//   seat commands -> seats (lease, joins, leaves, takeovers: seat_table.h)
//     -> tool targets (a seat not present has no tool in the scene)
//     -> loop::Simulation::step (every tool at once)
//     -> per present seat: contact stiffness estimate -> local contact model (feedback_model.h)
//     -> Feedback per seat.
//
// The networked server (server/network/networked_server.cc) is a DDS adapter around it (the
// commands come from a reader, the feedback goes to a writer through common/transport's
// wire_values.h), the offline run (server/session/offline_run.h) feeds it a scripted path, and the
// latency bench (bench/hvss_bench/latency_loop.cc) feeds it through delay lines: all three run the
// same glue. Single-threaded; no allocation per step.

#include "common/session/values.h"
#include "hvss/v1/scene.pb.h"
#include "server/loop/simulation.h"
#include "server/session/feedback_model.h"
#include "server/session/seat_table.h"

#include <cstdint>
#include <span>
#include <vector>

namespace hvss::session {

struct SessionOptions {
  std::int64_t lease_ns = 250'000'000;  // a seat without a command for this long has left
  // The stiffness estimate of the local contact model; prior_n_per_m < 0: the scene's penalty
  // stiffness.
  ContactStiffnessSettings stiffness{.prior_n_per_m = -1};
};

// One seat's share of a step.
struct SeatStep {
  bool present = false;
  SeatEvent event = SeatEvent::kNone;  // what this step changed for the seat (for the log)
  loop::StepResult result;             // its tool's result (zero force when absent)
  Feedback feedback;                   // what it is sent (when present)
  double normal_stiffness = 0;         // n^T S n of a valid model, N/m
};

class Session {
 public:
  // One seat per tool of `sim` (which must outlive the session).
  Session(loop::Simulation& sim, const v1::Scene& scene, const SessionOptions& options = {});

  // One server period at now_ns (the server's clock: CLOCK_MONOTONIC or virtual). newest[i] is
  // seat i's newest command (nullptr: none yet); tool_count() entries. The result stays valid
  // until the next step. feedback.server_time_ns is now_ns; an adapter may restamp it.
  std::span<const SeatStep> step(std::span<const SeatCommand* const> newest, std::int64_t now_ns);

  int seats() const { return seat_table_.size(); }
  const SeatState& seat(int i) const { return seat_table_.seat(i); }
  std::uint64_t steps() const { return steps_; }
  // The step's health (stability_guard.h): the same for every tool.
  loop::StepHealth health() const { return results_.front().health; }
  const loop::Simulation& simulation() const { return sim_; }

 private:
  loop::Simulation& sim_;
  SeatTable seat_table_;
  std::vector<ContactStiffnessEstimator> stiffness_;
  std::vector<loop::ToolTarget> targets_;
  std::vector<loop::StepResult> results_;
  std::vector<SeatStep> out_;
  Eigen::Vector3d start_;
  double radius_;
  std::uint64_t steps_ = 0;
};

}  // namespace hvss::session
