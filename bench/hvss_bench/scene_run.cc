#include "bench/hvss_bench/scene_run.h"

#include "server/loop/offline_run.h"
#include "server/loop/press_path.h"
#include "server/loop/trajectory.h"
#include "server/scene/scene_meshes.h"
#include "server/scene/tissue_scene.h"

namespace hvss::bench {

SceneRun run_press_tumour(v1::Scene scene, v1::DeformationMethod deformation,
                          v1::ForceMethod force) {
  scene.mutable_methods()->set_deformation(deformation);
  scene.mutable_methods()->set_force(force);
  auto tissue = scene::build_tissue_scene(scene, scene::load_scene_meshes(scene));
  const auto path = loop::press_tumour_path(tissue);
  loop::Simulation sim(scene, std::move(tissue));
  SceneRun run;
  run.period = sim.period();
  const auto summary = loop::run_offline(
      sim, path, [&run](const loop::StepResult& r, double) { run.steps.push_back(r); });
  run.cpu_ms = summary.cpu_ms;
  run.step_us_median = summary.step_us_median;
  run.step_us_p99 = summary.step_us_p99;
  return run;
}

}  // namespace hvss::bench
