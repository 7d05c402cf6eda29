#pragma once
// One offline run of a scene along a path with chosen methods, keeping every step's result:
// the raw material of the experiments (table3, and later hertz, pareto, stability).

#include "hvss/v1/scene.pb.h"
#include "server/loop/simulation.h"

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

}  // namespace hvss::bench
