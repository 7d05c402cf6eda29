#pragma once
// One offline run of a scene along a path with chosen methods, keeping every step's result:
// the raw material of the experiments (table3, and later hertz, pareto, stability).

#include "hvss/v1/scene.pb.h"
#include "server/loop/simulation.h"
#include "server/loop/trajectory.h"

#include <string>
#include <vector>

namespace hvss::bench {

struct SceneRun {
  std::vector<loop::StepResult> steps;
  double period = 0;  // server period (s)
  double cpu_ms = 0;
  double step_us_median = 0;
  double step_us_p99 = 0;
};

// Runs `scene` (already loaded) with the named methods along the built-in press_tumour path.
SceneRun run_press_tumour(v1::Scene scene, v1::DeformationMethod deformation,
                          v1::ForceMethod force);

// Every step of a run with its own wall and thread-CPU time (µs), for the experiments that chart
// cost (pareto, scaling): the per-step CPU time is immune to the time the thread waits for a core
// on a shared machine, the wall time is not.
struct TimedRun {
  std::vector<loop::StepResult> steps;
  std::vector<double> wall_us, cpu_us;
  double period = 0;              // server period (s)
  double cpu_s = 0;               // thread CPU time of the whole run
  int nodes = 0, tetrahedra = 0;  // of the scene's deformable objects
};

// Steps `sim` along `path` (the tool where the path is at the end of each step) until `end_s`
// of simulated time (0: the path's end).
TimedRun run_timed(loop::Simulation& sim, const loop::Trajectory& path, double end_s = 0);

// A validated scene (e.g. bench/hvss_bench/scene_variant.h) built and run along its press_tumour
// path with its own methods, timed, its nodes and tetrahedra counted.
TimedRun run_press_tumour_timed(const v1::Scene& scene);

}  // namespace hvss::bench
