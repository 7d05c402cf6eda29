#include "server/loop/simulation.h"

#include "common/stats/thread_cpu_time.h"
#include "server/deformation/make_deformation.h"
#include "server/response/make_force.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hvss::loop {
namespace {

// Thread CPU microseconds since `since` (CPU seconds), and `since` moved to now: consecutive stage
// times of one step. CPU, not wall time: on a shared machine a step's wall time includes the
// time the thread waited for a core, which would land in whichever stage was preempted.
double lap_us(double& since) {
  const double now = stats::thread_cpu_seconds();
  const double us = 1e6 * (now - since);
  since = now;
  return us;
}

}  // namespace

Simulation::Simulation(const v1::Scene& scene, scene::TissueScene tissue, int tools)
    : methods_(scene.methods()),
      tissue_(std::move(tissue)),
      loads_(tissue_.model.node_count()),
      preprocessing_{tissue_.tool.radius, scene.backtracking().step_amount(),
                     scene.backtracking().epsilon()},
      period_(1.0 / scene.timing().server_rate_hz()),
      substeps_(static_cast<int>(std::lround(period_ / scene.timing().tissue_dt_s()))) {
  if (tools < 1) throw std::invalid_argument("Simulation: needs at least one tool");
  for (int i = 0; i < tools; ++i) tools_.push_back(make_tool());
  one_target_.resize(tools_.size(), ToolTarget{tissue_.tool.start, false});
  one_result_.resize(tools_.size());
}

Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

Simulation::Tool Simulation::make_tool() const {
  Tool t;
  t.deformation = deformation::make_deformation(methods_);
  t.force = response::make_force(methods_);
  t.previous = tissue_.tool.start;
  return t;
}

StepResult Simulation::step(const Eigen::Vector3d& tool_target) {
  one_target_[0] = {tool_target, true};
  step(one_target_, one_result_);
  return one_result_[0];
}

void Simulation::step(std::span<const ToolTarget> targets, std::span<StepResult> out) {
  if (targets.size() != tools_.size() || out.size() != tools_.size()) {
    throw std::invalid_argument("Simulation::step: one target and one result per tool");
  }
  const double radius = tissue_.tool.radius;
  StageTimes times;
  double lap = stats::thread_cpu_seconds();
  for (std::size_t i = 0; i < tools_.size(); ++i) {
    Tool& tool = tools_[i];
    out[i] = StepResult{};
    out[i].tool = targets[i].centre;
    if (!targets[i].present) {
      // A tool that leaves takes its state with it: fresh methods for its next arrival, whose
      // first step starts at its new position (no sweep from where it was).
      if (tool.present) tool = make_tool();
      continue;
    }
    if (!tool.present) tool.previous = targets[i].centre;
    tool.present = true;

    // Preprocessing step (Sec. II-A).
    auto pre =
        collision::preprocess(tissue_.world, tool.previous, targets[i].centre, preprocessing_);
    out[i].first_contact = pre.first_contact;
    out[i].tunnelled = pre.tunnelled;
    if (pre.tunnelled) {
      spdlog::warn("t={:.3f}s: tool {} crossed a thin part of the tissue within one step", time(),
                   i);
    }
    tool.frame = deformation::ContactFrame{};
    tool.frame.tool_centre = targets[i].centre;
    tool.frame.tool_radius = radius;
    tool.frame.first_contact = pre.first_contact;
    tool.frame.contacts = std::move(pre.contacts);
    tool.frame.surfaces = &tissue_.surfaces;
    tool.frame.step_s = period_;
    out[i].contact = tool.frame.in_contact();
  }

  times.collision_us = lap_us(lap);

  // Deformation step (Sec. II-B) of every tool, their loads summed, then the tissue advances by
  // whole sub-steps.
  for (Tool& tool : tools_) {
    if (tool.present) tool.deformation->apply(tool.frame, tissue_.model, loads_);
  }
  loads_.commit(tissue_.model);
  times.deformation_us = lap_us(lap);
  int cg_iterations = 0;
  const StepHealth health = advance_tissue(cg_iterations);
  times.tissue_us = lap_us(lap);
  for (std::size_t i = 0; i < tools_.size(); ++i) {
    Tool& tool = tools_[i];
    if (!tool.present) continue;
    tool.deformation->after_tissue_step(tool.frame, tissue_.model);
    tool.frame.reaction = tool.deformation->contact_reaction();
    // In contact: the tool overlaps the tissue, or its contact pushes on it (the contact
    // surface's hold keeps faces a few tens of um outside the tool, contact_surface.h).
    if (tool.frame.reaction.force.squaredNorm() > 0) out[i].contact = true;
  }
  times.deformation_us += lap_us(lap);
  // Refit only what a tool can touch (the scene's tool.touches: nothing else is ever queried).
  for (int s = 0; s < static_cast<int>(tissue_.surfaces.size()); ++s) {
    if (tissue_.surfaces[static_cast<std::size_t>(s)].tool_contact) {
      tissue_.world.update(s, tissue_.model.positions());
    }
  }
  times.collision_us += lap_us(lap);

  ++steps_;
  const bool tissue_finite = tissue_.model.finite();
  for (std::size_t i = 0; i < tools_.size(); ++i) {
    Tool& tool = tools_[i];
    StepResult& r = out[i];
    r.time = time();
    r.cg_iterations = cg_iterations;
    r.finite = tissue_finite;
    r.health = health;
    if (!tool.present) continue;
    // What the user sees: how deep the tool still is in the tissue after this step's deformation
    // (Table I's "penetration"), not the depth the preprocessing found before it.
    for (const auto& c : tissue_.world.sphere_contacts(r.tool, radius)) {
      r.penetration = std::max(r.penetration, c.depth);
    }
    times.collision_us += lap_us(lap);
    // Force-feedback step (Sec. II-C). A non-finite force never leaves the server.
    r.force = tool.force->tool_force(tool.frame, tissue_.model);
    r.finite = tissue_finite && r.force.allFinite();
    if (!r.force.allFinite() || health == StepHealth::kRestored) r.force.setZero();
    if (limits_.enabled && r.force.norm() > limits_.max_tool_force) {
      r.force *= limits_.max_tool_force / r.force.norm();
      r.force_limited = true;
    }
    r.tool_stiffness = tool.force->tool_stiffness();
    if (r.tool_stiffness && !r.tool_stiffness->allFinite()) r.tool_stiffness.reset();
    tool.previous = r.tool;
    times.force_us += lap_us(lap);
  }
  for (StepResult& r : out) r.stage_us = times;
}

void Simulation::run_substeps(int count, double dt, int& cg_iterations) {
  for (int s = 0; s < count; ++s) {
    tissue_.model.step(dt);
    cg_iterations += tissue_.model.last_step_stats().cg_iterations;
  }
}

StepHealth Simulation::advance_tissue(int& cg_iterations) {
  const double dt = period_ / substeps_;
  if (!limits_.enabled) {
    run_substeps(substeps_, dt, cg_iterations);
    return StepHealth::kOk;
  }
  snapshot_.take(tissue_.model);
  run_substeps(substeps_, dt, cg_iterations);
  if (within_limits(tissue_.model, limits_)) return StepHealth::kOk;

  // Left the stable region: undo, and retry the same loads with a finer step.
  const int n = std::max(2, limits_.subdivision);
  snapshot_.restore(tissue_.model, false);
  run_substeps(substeps_ * n, dt / n, cg_iterations);
  StepHealth health = StepHealth::kSubdivided;
  if (!within_limits(tissue_.model, limits_)) {
    snapshot_.restore(tissue_.model, true);
    health = StepHealth::kRestored;
  }
  if (time() - last_warning_time_ >= 1.0) {  // at most one warning per simulated second
    last_warning_time_ = time();
    spdlog::warn(
        "t={:.3f}s: the tissue left the stable region (a node faster than {} m/s or not finite): "
        "{}",
        time(), limits_.max_node_speed,
        health == StepHealth::kSubdivided
            ? fmt::format("step retried with {}x finer sub-steps", n)
            : std::string("the step was undone (tissue restored at rest, force zero)"));
  }
  return health;
}

}  // namespace hvss::loop
