#pragma once
// What the running server does when a step leaves the stable region: the tissue's
// sub-steps of one server step are checked, and a bad one is undone and retried subdivided, or
// undone for good — so the client never gets a force from a blown-up state.
//
// Detection, after the sub-steps: a NaN/Inf anywhere in the tissue, or a node faster than
// max_node_speed (tissue driven by a hand-held tool at < 1 m/s moves at a few cm/s; a node at
// metres per second is an explicit integrator past its step limit or a contact spring too stiff
// for the step — Table I's "bad stability", measured by `hvss-bench stability`).
// Response: the state from before the sub-steps is restored and the sub-steps are run again
// `subdivision` times as many at a correspondingly smaller dt (the same loads, so the retry is the
// same physics, only better resolved). If that is still bad, the state is restored, at rest, and
// the step's force is zero (the object is restored to its last good state). Either way the step
// says so in StepResult::health, and Simulation logs a warning at most once a second.
// The tool force is bounded too: a finite force above max_tool_force is scaled down to it.

#include <Eigen/Core>

#include <span>
#include <vector>

namespace hvss::tissue {
class MassPointModel;
}

namespace hvss::loop {

struct StabilityLimits {
  bool enabled = true;
  double max_node_speed = 5.0;   // m/s (see above)
  int subdivision = 4;           // sub-steps of the retry per original sub-step (>= 2)
  double max_tool_force = 20.0;  // N: 2.5 x the PHANToM Desktop's 7.9 N peak
};

enum class StepHealth {
  kOk,
  kSubdivided,  // the first try left the stable region; the subdivided retry did not
  kRestored,    // both did: the tissue is back at its state before the step, at rest
};
const char* to_string(StepHealth h);

// The tissue state before a step's sub-steps, to undo them.
class TissueSnapshot {
 public:
  void take(const tissue::MassPointModel& model);
  // Puts every free node back (positions; velocities, or zero when `at_rest`).
  void restore(tissue::MassPointModel& model, bool at_rest) const;

 private:
  std::vector<Eigen::Vector3d> position_, velocity_;
};

// True when the model is finite and no node is faster than the limit.
bool within_limits(const tissue::MassPointModel& model, const StabilityLimits& limits);

}  // namespace hvss::loop
