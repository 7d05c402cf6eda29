#pragma once
// A whole-model run shared by the preconditioner tests: an 80 x 20 x 20 mm bar (16 x 4 x 4
// cells) clamped at x = 0, damped as the kidney scene, its tip node pulled down by a force ramped
// to 0.02 N over 50 steps and held, 150 implicit steps of 2 ms.

#include <Eigen/Core>

#include <algorithm>
#include <vector>

#include "server/tissue/mass_point_model.h"
#include "tests/unit/tissue/tissue_test_util.h"

namespace hvss::tissue::testing {

inline BodySpec tip_loaded_bar_body(TissueModelKind kind) {
  BodySpec b = box_body("bar", 16, 4, 4, {0.08, 0.02, 0.02}, soft_material(0.01));
  b.model = kind;
  b.fixed_nodes = nodes_with_x_below(b.mesh, 1e-9);
  return b;
}

// Final positions; *iterations = the CG iterations of the run; every step finite or *finite
// false.
inline std::vector<Eigen::Vector3d> run_tip_loaded_bar(TissueModelKind kind,
                                                       ImplicitSolverOptions::Preconditioner pc,
                                                       long* iterations, bool* finite) {
  MassPointModel model({tip_loaded_bar_body(kind)}, {}, IntegratorKind::implicit_euler);
  ImplicitSolverOptions o;
  o.preconditioner = pc;
  o.coarse_nodes_per_aggregate = 40;
  model.set_solver_options(o);
  int tip = 0;
  for (int i = 0; i < model.node_count(); ++i) {
    if (model.positions()[i].x() > model.positions()[tip].x()) tip = i;
  }
  *iterations = 0;
  *finite = true;
  for (int k = 0; k < 150; ++k) {
    model.set_external_force(tip, {0, 0, -0.02 * std::min(1.0, k / 50.0)});
    model.step(2e-3);
    *finite = *finite && model.finite();
    *iterations += model.last_step_stats().cg_iterations;
  }
  return std::vector<Eigen::Vector3d>(model.positions().begin(), model.positions().end());
}

}  // namespace hvss::tissue::testing
