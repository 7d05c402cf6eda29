#pragma once
// Region sleeping (model no more than the scene needs): which mass points a step
// integrates. A free node that has been quiet — |v| <= sleep_velocity and |net force| <=
// sleep_force — for sleep_steps consecutive steps falls asleep: its velocity is zeroed and it
// becomes a Dirichlet node of the following steps, held where it is exactly like a fixed node
// (Baraff & Witkin 1998, Sec. 5.3). Only the constraints with at least one awake node are
// evaluated (the active set), so the cost of a step follows the moving region.

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "server/tissue/active_set.h"
#include "server/tissue/constraint_set.h"
#include "server/tissue/node_state.h"

namespace hvss::tissue {

struct SleepThresholds {
  double velocity = 1e-6;  // [m/s]
  double force = 1e-6;     // [N]
  int steps = 10;
};

// Waking, the wake front: after every step the asleep nodes that share an active constraint with
// an awake node (the front) get their net force at the new state — the active constraints' force
// plus the frozen force of their inactive constraints (kept per node: added when a constraint
// falls inactive, removed when it wakes; the constraint's nodes do not move in between), plus
// the external load and gravity — and those above 2 sleep_force wake (the factor 2 is the
// hysteresis that keeps a node on the threshold from waking and sleeping every other step). A
// load change beyond sleep_force on an asleep node (a contact) wakes it at once (load_wakes);
// the kinematic placement of a node (contact surface) wakes it (wake).
// An implicit step moves the whole connected region at once (a quasi-static press bends the whole
// body within one step), so a front that advanced one layer per step would lag the awake run by up
// to the whole press (0.9 mm on a 40 mm block). MassPointModel::step therefore redoes
// a step whose front is not quiet with the front woken and widened by rings that grow on each
// retry (wake_around), an active-set iteration like a contact solver's: the kept step has a quiet
// front, or every node awake when five widenings were not enough.
//
// What sleeping costs in accuracy: an asleep node carries an unbalanced force of at most
// 2 sleep_force, i.e. a static position error ~ 2 sleep_force / k_node, and its motion below
// sleep_velocity is dropped. Tests: tests/unit/tissue/region_sleeping_test.cc.
class ActiveRegion {
 public:
  ActiveRegion() = default;
  // Every free node awake.
  ActiveRegion(const ConstraintSet& cs, std::span<const std::uint8_t> fixed);

  // The active set (valid until the region next changes). Everything awake: every constraint and
  // node, fixed nodes frozen (the same passes as without sleeping).
  ActiveSet view(const ConstraintSet& cs);
  // Bumped whenever the set of awake nodes changes (for the coarse space's mask).
  std::uint64_t generation() const { return generation_; }

  bool asleep(int node) const { return asleep_[static_cast<std::size_t>(node)] != 0; }
  int awake_count() const { return awake_; }  // free awake nodes
  int free_count() const { return free_; }
  bool everything_asleep() const { return awake_ == 0; }

  // Wakes one node (no-op if awake or fixed); call before changing its state.
  void wake(int node, const ConstraintSet& cs, std::span<const Eigen::Vector3d> x,
            std::span<const Eigen::Vector3d> v);
  void wake_all();
  // Whether setting the load on an asleep node to `effective` [N] (at its frozen position) must
  // wake it: the load moved more than `threshold` from the one it fell asleep with.
  bool load_wakes(int node, const Eigen::Vector3d& effective, double threshold) const;

  // Wakes the nodes within `rings` constraint-graph rings of each seed (the seeds included).
  void wake_around(std::span<const int> seeds, int rings, const ConstraintSet& cs,
                   std::span<const Eigen::Vector3d> x, std::span<const Eigen::Vector3d> v);

  // After a step, the wake front: the asleep nodes sharing an active constraint with an awake node
  // whose net force at the new state exceeds 2 sleep_force (see the header comment). Returns
  // them (valid until the next call); wakes nothing.
  std::span<const int> front(const ConstraintSet& cs, const NodeState& s, const Loads& loads,
                             const SleepThresholds& thresholds);
  // After a step that is kept: the quiet test of the nodes that were awake, with their net force
  // at the step's start, `net_force` (per node); nodes quiet for thresholds.steps fall asleep
  // (v = 0).
  void settle(const ConstraintSet& cs, NodeState& s, const Loads& loads,
              std::span<const Eigen::Vector3d> net_force, const SleepThresholds& thresholds);

 private:
  struct Incidence {
    ConstraintFamily family;
    int index;
  };
  bool any_awake(const ConstraintSet& cs, ConstraintFamily family, int index) const;
  void fall_asleep(const ConstraintSet& cs, std::span<const int> nodes, NodeState& s,
                   const Loads& loads);
  void rebuild(const ConstraintSet& cs);
  std::vector<std::uint8_t>& status(ConstraintFamily f) {
    return active_[static_cast<std::size_t>(f)];
  }

  std::vector<std::uint8_t> fixed_, asleep_, frozen_;
  std::vector<int> quiet_;
  std::vector<Eigen::Vector3d> inactive_force_;  // of the inactive constraints, per node
  std::vector<Eigen::Vector3d> load_at_sleep_;   // effective external load when it fell asleep
  std::array<std::vector<std::uint8_t>, kConstraintFamilies> active_;
  std::array<std::vector<int>, kConstraintFamilies> lists_;
  std::array<std::vector<int>, kConstraintFamilies> boundary_;  // active, with an asleep node
  std::vector<int> nodes_;                                      // free awake nodes
  std::vector<int> incidence_offset_;
  std::vector<Incidence> incidence_;
  std::vector<Eigen::Vector3d> front_force_;  // scratch of front(), zero between calls
  std::vector<int> touched_, sleepers_, woken_, ring_;
  std::vector<std::uint8_t> seen_;
  int awake_ = 0, free_ = 0;
  bool dirty_ = true;
  std::uint64_t generation_ = 0;
};

}  // namespace hvss::tissue
