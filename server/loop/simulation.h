#pragma once
// One server step of the hybrid collision response, at a fixed period (no remainder-time
// division, so a run is deterministic for a scene and an input sequence):
//   preprocessing (FCL detect + Algorithm I) -> deformation step -> tissue sub-steps
//   -> collision refit -> force-feedback step.

#include "hvss/v1/scene.pb.h"
#include "server/collision/preprocessing.h"
#include "server/deformation/deformation_method.h"
#include "server/response/force_method.h"
#include "server/scene/tissue_scene.h"

#include <Eigen/Core>

#include <memory>
#include <optional>

namespace hvss::loop {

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
};

class Simulation {
 public:
  Simulation(const v1::Scene& scene, scene::TissueScene tissue);

  // Advances one server period with the tool centre at `tool_target`.
  StepResult step(const Eigen::Vector3d& tool_target);

  double period() const { return period_; }
  double time() const { return static_cast<double>(steps_) * period_; }
  const scene::TissueScene& tissue() const { return tissue_; }
  std::string_view deformation_name() const { return deformation_->name(); }
  std::string_view force_name() const { return force_->name(); }

 private:
  scene::TissueScene tissue_;
  std::unique_ptr<deformation::DeformationMethod> deformation_;
  std::unique_ptr<response::ForceMethod> force_;
  collision::PreprocessingSettings preprocessing_;
  double period_ = 0;
  int substeps_ = 1;
  long steps_ = 0;
  Eigen::Vector3d previous_tool_;
};

}  // namespace hvss::loop
