#include "server/loop/simulation.h"

#include "server/deformation/make_deformation.h"
#include "server/response/make_force.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

namespace hvss::loop {

Simulation::Simulation(const v1::Scene& scene, scene::TissueScene tissue)
    : tissue_(std::move(tissue)),
      deformation_(deformation::make_deformation(scene.methods())),
      force_(response::make_force(scene.methods())),
      preprocessing_{tissue_.tool.radius, scene.backtracking().step_amount(),
                     scene.backtracking().epsilon()},
      period_(1.0 / scene.timing().server_rate_hz()),
      substeps_(static_cast<int>(std::lround(period_ / scene.timing().tissue_dt_s()))),
      previous_tool_(tissue_.tool.start) {}

StepResult Simulation::step(const Eigen::Vector3d& tool_target) {
  StepResult out;
  out.tool = tool_target;

  // Preprocessing step (Sec. II-A).
  auto pre = collision::preprocess(tissue_.world, previous_tool_, tool_target, preprocessing_);
  out.first_contact = pre.first_contact;
  out.tunnelled = pre.tunnelled;
  if (pre.tunnelled) {
    spdlog::warn("t={:.3f}s: the tool crossed a thin part of the tissue within one step", time());
  }
  deformation::ContactFrame frame{tool_target, tissue_.tool.radius, pre.first_contact,
                                  std::move(pre.contacts), &tissue_.surfaces};
  out.contact = frame.in_contact();

  // Deformation step (Sec. II-B), then the tissue advances by whole sub-steps.
  deformation_->apply(frame, tissue_.model);
  const double dt = period_ / substeps_;
  for (int i = 0; i < substeps_; ++i) {
    tissue_.model.step(dt);
    out.cg_iterations += tissue_.model.last_step_stats().cg_iterations;
  }
  deformation_->after_tissue_step(frame, tissue_.model);
  for (int s = 0; s < static_cast<int>(tissue_.surfaces.size()); ++s) {
    tissue_.world.update(s, tissue_.model.positions());
  }

  // What the user sees: how deep the tool still is in the tissue after this step's deformation
  // (Table I's "penetration"), not the depth the preprocessing found before it.
  for (const auto& c : tissue_.world.sphere_contacts(tool_target, tissue_.tool.radius)) {
    out.penetration = std::max(out.penetration, c.depth);
  }

  // Force-feedback step (Sec. II-C). A non-finite force never leaves the server.
  out.force = force_->tool_force(frame, tissue_.model);
  out.finite = tissue_.model.finite() && out.force.allFinite();
  if (!out.force.allFinite()) out.force.setZero();
  out.tool_stiffness = force_->tool_stiffness();
  if (out.tool_stiffness && !out.tool_stiffness->allFinite()) out.tool_stiffness.reset();

  previous_tool_ = tool_target;
  ++steps_;
  out.time = time();
  return out;
}

}  // namespace hvss::loop
