#pragma once
// Options and per-step statistics of the implicit integrator's conjugate-gradient solve.

namespace hvss::tissue {

struct ImplicitSolverOptions {
  // Stop when |b - A dv| <= cg_tolerance |b| (2-norm of the residual relative to the right-hand
  // side h (f - h K v)). 1e-2 measured on the kidney-sized scene (docs/PERFORMANCE_TISSUE.md):
  // ~8 iterations per 2 ms step, position error vs a 1e-10 solve 0.4 um over 1 s (0.01 % of the
  // 3.6 mm deformation, ~1600x below backward Euler's own deviation from a fine Verlet run).
  double cg_tolerance = 1e-2;
  int cg_max_iterations = 200;  // safety cap; a step that hits it keeps the partial solution
  bool warm_start = true;       // start CG from the previous step's dv
};

struct StepStats {
  int cg_iterations = 0;  // 0 for Verlet
  double cg_relative_residual = 0;
  bool cg_converged = true;
};

}  // namespace hvss::tissue
