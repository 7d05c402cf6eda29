#pragma once
// Options and per-step statistics of the implicit integrator's conjugate-gradient solve, and of
// sleeping (both integrators).

#include <functional>

namespace hvss::tissue {

struct ImplicitSolverOptions {
  // Stop when |b - A dv| <= max(cg_tolerance |b|, h cg_force_floor sqrt(n_free)) (2-norm of the
  // residual of the right-hand side b = h (f - h K v)). 1e-2 on the kidney scene: ~8 iterations
  // per 2 ms step, and a position error against a 1e-10 solve far below backward Euler's own
  // deviation from a fine Verlet run (docs/PERFORMANCE.md).
  double cg_tolerance = 1e-2;
  // Absolute floor of the stopping test, as an RMS force per free node [N]: b is an impulse
  // (N s), so the floor is h * cg_force_floor * sqrt(n_free). Without it a scene at (or near)
  // rest has |b| ~ round-off and the relative test makes CG iterate on noise (~12 iterations on
  // the real kidney at rest). 1e-9 N is ~1e-5 of a kidney node's weight and ~1e-8 of the tool
  // force; the velocity error it allows is ~|r| / (h^2 k_node) ~ 1e-10 m/s (k_node ~ 1e3 N/m),
  // and it is ~1e7 above the round-off of the internal forces (~1e-16 N). 0 disables.
  double cg_force_floor = 1e-9;
  int cg_max_iterations = 200;  // safety cap; a step that hits it keeps the partial solution
  bool warm_start = true;       // start CG from the previous step's dv
  // Polynomial extrapolation of the warm start over the last steps' dv = h a: 0 = dv_{n-1},
  // 1 = 2 dv_{n-1} - dv_{n-2}, 2 = 3 dv_{n-1} - 3 dv_{n-2} + dv_{n-3}.
  // On the kidney order 1 cuts CG iterations 1.4-2.4x under load; order 2 overshoots (more
  // iterations than order 0; docs/PERFORMANCE.md).
  int warm_start_order = 1;

  // Preconditioner of the CG solve: block-Jacobi (the 3x3 diagonal blocks), or two-level
  // additive Schwarz = block-Jacobi + a coarse solve on the rigid motions of spatial aggregates
  // (coarse_space.h), the default: the fastest on the kidney (docs/PERFORMANCE.md).
  // sparse_factor: a sparse Cholesky factor of the system of an earlier step (sparse_factor.h),
  // refactored every factor_refresh_steps solves and whenever the active set changes (slower
  // than two_level on the kidney).
  enum class Preconditioner { block_jacobi, two_level, sparse_factor };
  Preconditioner preconditioner = Preconditioner::two_level;
  int coarse_nodes_per_aggregate = 50;  // connected aggregates of the mesh graph (coarse_space.h)
  bool coarse_rotations = true;         // 6 dofs per aggregate (3 without)
  // P^T A P is rebuilt and refactored every this many solves (a lagged SPD preconditioner keeps
  // CG exact; it only costs iterations).
  int coarse_refresh_steps = 25;
  // A refresh (LinearisedSystem::galerkin) is spread over this many solves and its factor made
  // in the next one, so no one step pays all of it; 1: all in one solve.
  int coarse_refresh_parts = 5;
  int factor_refresh_steps = 25;

  // A deadline per tissue step (MassPointModel::step, its region-sleeping retries included) [s]
  // on `clock`, so that a burst of CG work (a contact appearing, a fast tool) never pushes the
  // server step past its period: once step_budget has passed since the step began, CG stops after
  // the product it is in (each solve makes at least cg_budget_min_iterations) and keeps its
  // iterate. PCG's iterate never has a larger energy-norm error than its start, so the state
  // stays as bounded as the warm start. The step reports the hit (StepStats::budget_hit and the
  // residual left) and carries the unsolved part into the next step (implicit_euler_integrator.h).
  // 0: no deadline (a step always runs to cg_tolerance or cg_max_iterations). Scenes set it from
  // the server period (scene.proto, solver.step_budget_fraction). A region-sleeping retry
  // (active_region.h) is not started once the deadline has passed: the step keeps its attempt and
  // the next step's solve takes up the front.
  double step_budget = 0;
  // Products every solve makes whatever the deadline: under a budget binding in every step, the
  // mass-point kidney held at 5 products per step and diverged at 4 (docs/PERFORMANCE.md, "Step
  // deadline"), so an overloaded server (a slow build, a busy host) degrades instead of failing.
  int cg_budget_min_iterations = 5;
  // The deadline's clock [s]; empty: the calling thread's CPU time (stats::thread_cpu_seconds),
  // what the server's stage times use, so time the thread spent preempted is not taken from the
  // solve. Tests inject a virtual clock (e.g. one that advances per call: an iteration budget).
  std::function<double()> clock = {};

  // Region sleeping (active_region.h), per node: a free node that has had |v| <= sleep_velocity
  // and |net force| <= sleep_force for sleep_steps consecutive steps is put at rest and held
  // still (a Dirichlet node of the solve) until something wakes it: its net force above
  // 2 sleep_force (the wake front: a neighbour moved), a load change beyond sleep_force on it,
  // move_node, or (every node) gravity or new solver options. When every node sleeps, step()
  // returns at once. An asleep node carries at most 2 sleep_force unbalanced, a position error
  // ~ 2 sleep_force / k_node, plus what sleep_velocity would still have moved (~nm at these
  // defaults; the force error sleeping costs: docs/RESULTS.md, "Region sleeping").
  bool sleeping = true;
  double sleep_velocity = 1e-6;  // [m/s]
  double sleep_force = 1e-6;     // [N]
  int sleep_steps = 10;
};

struct StepStats {
  int cg_iterations = 0;  // 0 for Verlet
  double cg_relative_residual = 0;
  bool cg_converged = true;
  bool asleep = false;    // the step was skipped: the model sleeps
  int awake_nodes = 0;    // free nodes the step integrated (region sleeping)
  int sleep_retries = 0;  // times the step was redone with a wider awake region (active_region.h)
  // CG stopped on ImplicitSolverOptions::step_budget before it converged (cg_relative_residual
  // is then what it left, |b - A dv| / |b|, carried into the next step), or a sleeping retry was
  // skipped on it, or part of a coarse refresh was put off (implicit_euler_integrator.cc).
  bool budget_hit = false;
};

// Running totals of a model's steps (MassPointModel::solver_totals), for summaries.
struct SolverTotals {
  long steps = 0;                  // step() calls that integrated (not asleep)
  long cg_iterations = 0;          // products over all solves, retries included
  long budget_hits = 0;            // steps that hit step_budget
  double worst_residual_left = 0;  // largest cg_relative_residual of a budget-hit step
};

}  // namespace hvss::tissue
