#pragma once
// One server step of the hybrid collision response, at a fixed period (no remainder-time
// division, so a run is deterministic for a scene and an input sequence):
//   preprocessing (FCL detect + Algorithm I) -> deformation step -> tissue sub-steps
//   -> collision refit -> force-feedback step.

#include "hvss/v1/scene.pb.h"
#include "server/collision/preprocessing.h"
#include "server/deformation/deformation_method.h"
#include "server/loop/stability_guard.h"
#include "server/response/force_method.h"
#include "server/scene/tissue_scene.h"

#include <Eigen/Core>

#include <memory>
#include <optional>
#include <span>
#include <vector>

namespace hvss::loop {

// Thread CPU time of the stages of one server step (µs), shared by every tool of the step: what
// the scaling experiment splits (hvss-bench scaling). collision = preprocessing (FCL + Algorithm I)
// + the BVH refit + the penetration query; tissue = the sub-steps, with the guard's retries.
struct StageTimes {
  double collision_us = 0;
  double deformation_us = 0;
  double tissue_us = 0;
  double force_us = 0;
};

struct StepResult {
  double time = 0;                // simulated time at the end of the step (s)
  Eigen::Vector3d tool{0, 0, 0};  // tool centre used this step (m)
  bool contact = false;
  Eigen::Vector3d force{0, 0, 0};  // response force on the tool (N)
  double penetration = 0;          // deepest tool penetration into the tissue after the step (m)
  std::optional<Eigen::Vector3d> first_contact;  // Algorithm I result when contact began
  bool tunnelled = false;
  bool finite = true;     // the tissue state is free of NaN/Inf
  int cg_iterations = 0;  // summed over this step's tissue sub-steps (0 while asleep)
  // The force method's local stiffness -dF/dx at this step (ForceMethod::tool_stiffness; N/m),
  // when it has one: the client's local contact model uses it (network/feedback_model.h).
  std::optional<Eigen::Matrix3d> tool_stiffness;
  // Whether the step left the stable region and how it was handled (stability_guard.h); the same
  // for every tool of the step.
  StepHealth health = StepHealth::kOk;
  bool force_limited = false;  // the force was above StabilityLimits::max_tool_force and scaled
  StageTimes stage_us;
};

// One tool's target for a step. An absent tool (a seat no client drives) is out of the scene:
// nothing collides with it, it loads nothing, and its methods start afresh when it comes back.
struct ToolTarget {
  Eigen::Vector3d centre{0, 0, 0};
  bool present = true;
};

// Several tools (one per seat) act on one tissue: each has its own deformation and force
// method objects (their state, e.g. inserted springs, is per tool), their loads are summed
// (deformation/contact_loads.h) and the tissue advances once per step for all of them. Tools do
// not collide with each other (not modelled; docs/MULTISEAT.md).
class Simulation {
 public:
  Simulation(const v1::Scene& scene, scene::TissueScene tissue, int tools = 1);
  ~Simulation();
  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;

  // Advances one server period; out[i] is tool i's result (an absent tool's is zero force, no
  // contact). Both spans hold tool_count() entries.
  void step(std::span<const ToolTarget> targets, std::span<StepResult> out);
  // One-tool convenience: tool 0 at `tool_target` (the others absent).
  StepResult step(const Eigen::Vector3d& tool_target);

  // The running system's response to leaving the stable region (stability_guard.h); on by
  // default, off for the stability maps that chart where the bare methods fail.
  void set_stability_limits(const StabilityLimits& limits) { limits_ = limits; }
  const StabilityLimits& stability_limits() const { return limits_; }

  int tool_count() const { return static_cast<int>(tools_.size()); }
  double period() const { return period_; }
  double time() const { return static_cast<double>(steps_) * period_; }
  const scene::TissueScene& tissue() const { return tissue_; }
  std::string_view deformation_name() const { return tools_.front().deformation->name(); }
  std::string_view force_name() const { return tools_.front().force->name(); }

 private:
  struct Tool {
    std::unique_ptr<deformation::DeformationMethod> deformation;
    std::unique_ptr<response::ForceMethod> force;
    Eigen::Vector3d previous{0, 0, 0};  // centre at the end of the last step it was present
    bool present = false;
    deformation::ContactFrame frame;
  };
  Tool make_tool() const;
  // The tissue sub-steps of one server step, guarded (stability_guard.h).
  StepHealth advance_tissue(int& cg_iterations);
  void run_substeps(int count, double dt, int& cg_iterations);

  v1::Methods methods_;
  scene::TissueScene tissue_;
  std::vector<Tool> tools_;
  deformation::ContactLoads loads_;
  collision::PreprocessingSettings preprocessing_;
  double period_ = 0;
  int substeps_ = 1;
  long steps_ = 0;
  StabilityLimits limits_;
  TissueSnapshot snapshot_;
  double last_warning_time_ = -1e9;
  std::vector<ToolTarget> one_target_;  // step(Vector3d)'s scratch
  std::vector<StepResult> one_result_;
};

}  // namespace hvss::loop
